// Would four pairs per lane pay? The geometry and law of touching pairs (the arithmetic of
// pendular::pairGeometry and Law2_ScGeom_CapillaryHertzPhys_Pendular::pairLaw for a wet
// contact: Hertz, Mindlin with the stiffness rescaling and the Coulomb limit, normal
// damping, the bridge's contact force, torques) three ways on the same synthetic pairs:
//   branches  the plugin's way, one pair at a time with its if's;
//   selects   one pair at a time, the if's made selections (x * 1 where not taken: exact);
//   lanes     four pairs at once (GCC vector extensions), the same selections.
// The forces are summed into the bodies in table order in all three, so they must agree
// bit for bit (checked). Built twice by `make bench-lanes`: for x86-64's baseline (SSE2,
// two doubles a register) and with AVX2 (four; no FMA, whose contraction would change
// the numbers). Prints ns per pair and the ratios, median and range over rounds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>
#ifdef __AVX__
#include <immintrin.h>
#endif

typedef double v4d __attribute__((vector_size(32)));

inline double root(double x) { return std::sqrt(x); }
inline v4d    root(v4d x)
{
#ifdef __AVX__
	return v4d(_mm256_sqrt_pd(__m256d(x)));
#else
	return v4d { std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3]) };
#endif
}
template <class T> inline T larger(T a, T b) { return a < b ? b : a; } // std::max's order

template <class T> struct V3 {
	T x, y, z;
};
template <class T> inline V3<T> operator+(V3<T> a, V3<T> b) { return { a.x + b.x, a.y + b.y, a.z + b.z }; }
template <class T> inline V3<T> operator-(V3<T> a, V3<T> b) { return { a.x - b.x, a.y - b.y, a.z - b.z }; }
template <class T> inline V3<T> operator-(V3<T> a) { return { -a.x, -a.y, -a.z }; }
template <class T> inline V3<T> operator*(T s, V3<T> a) { return { s * a.x, s * a.y, s * a.z }; }
template <class T> inline V3<T> operator*(V3<T> a, T s) { return { a.x * s, a.y * s, a.z * s }; }
template <class T> inline V3<T> operator/(V3<T> a, T s) { return { a.x / s, a.y / s, a.z / s }; }
template <class T> inline T     dot(V3<T> a, V3<T> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> inline V3<T> cross(V3<T> a, V3<T> b) { return { a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x }; }

// Bodies and pairs in flat arrays (structure of arrays); a pair's ``shift`` makes it touch.
struct Scene {
	int                 n = 0, pairs = 0;
	std::vector<double> px, py, pz, vx, vy, vz, wx, wy, wz, r;
	std::vector<int>    id1, id2;
	std::vector<double> sx, sy, sz;                          // shift of body 2
	std::vector<double> fx, fy, fz, ks, nx, ny, nz, sliding; // pair state
	std::vector<double> Fx, Fy, Fz, Tx, Ty, Tz;              // body sums
	double dt = 1e-3, kno = 2e4, kso = 1.6e4, tanPhi = 0.3, zeta = 0.5, mass = 0.52, fCap = -0.05;
};

template <class T> struct Pair {
	V3<T> p1, p2, v1, v2, w1, w2, nPrev, ft;
	T     r1, r2, ks;
};

template <class T> struct Result {
	V3<T> force, torque1, torque2, ft, n;
	T     ks, sliding;
};

// One pair (or four): geometry, then the law. ``Branches``: the if's as the plugin has them.
template <bool Branches, class T> inline Result<T> contact(const Pair<T>& q, const Scene& s)
{
	const T dt = T {} + s.dt;
	V3<T>   d    = q.p2 - q.p1;
	const T norm = root(dot(d, d));
	const V3<T> n   = d / norm;
	const T     pen = q.r1 + q.r2 - norm;
	const T     alpha = (q.r1 + q.r2) / (q.r1 + q.r2 - pen);
	V3<T>       rv    = (q.v2 - q.v1) * alpha + cross(q.w2, -q.r2 * n) - cross(q.w1, q.r1 * n);
	rv                = rv - dot(n, rv) * n;
	const V3<T> du    = rv * dt;
	const V3<T> axis  = cross(q.nPrev, n);
	const T     angle = dt * 0.5 * dot(q.nPrev, q.w1 + q.w2);
	const V3<T> twist = angle * q.nPrev;
	V3<T>       ft    = q.ft;
	ft                = ft - cross(ft, axis);
	ft                = ft - cross(ft, twist);
	const T sq        = root(pen);
	const T fe        = s.kno * pen * sq;
	const T kn        = 1.5 * s.kno * sq;
	const T ksNew     = s.kso * sq;
	const T limit     = s.tanPhi * fe;
	T       slide;
	if constexpr (Branches) {
		if (ksNew < q.ks) ft = ft * (ksNew / q.ks);
		ft       = ft - ksNew * du;
		const T f2 = dot(ft, ft);
		slide      = 0;
		if (!(f2 <= limit * limit)) ft = ft * (limit / root(f2)), slide = 1;
	} else {
		const T one = T {} + 1.0;
		ft          = ft * (ksNew < q.ks ? ksNew / q.ks : one);
		ft          = ft - ksNew * du;
		const T f2  = dot(ft, ft);
		const auto over = f2 <= limit * limit;
		ft          = ft * (over ? one : limit / root(f2));
		slide       = over ? T {} : one;
	}
	const T     vApproach = -dot(n, q.v2 - q.v1);
	const T     fv        = larger(2 * s.zeta * root(s.mass * kn) * vApproach, -fe);
	const V3<T> fn        = (fe + fv + s.fCap) * n;
	Result<T>   out;
	out.force   = -fn - ft;
	out.torque1 = (q.r1 - 0.5 * pen) * cross(n, out.force);
	out.torque2 = (q.r2 - 0.5 * pen) * cross(n, out.force);
	out.ft = ft, out.n = n, out.ks = ksNew, out.sliding = slide;
	return out;
}

inline void add(Scene& s, int i, double x, double y, double z, double sign, bool torque)
{
	auto& X = torque ? s.Tx : s.Fx;
	auto& Y = torque ? s.Ty : s.Fy;
	auto& Z = torque ? s.Tz : s.Fz;
	X[i] += sign * x, Y[i] += sign * y, Z[i] += sign * z;
}

template <bool Branches> void passOne(Scene& s)
{
	for (int k = 0; k < s.pairs; k++) {
		const int    a = s.id1[k], b = s.id2[k];
		Pair<double> q { { s.px[a], s.py[a], s.pz[a] }, { s.px[b] + s.sx[k], s.py[b] + s.sy[k], s.pz[b] + s.sz[k] },
			         { s.vx[a], s.vy[a], s.vz[a] }, { s.vx[b], s.vy[b], s.vz[b] }, { s.wx[a], s.wy[a], s.wz[a] },
			         { s.wx[b], s.wy[b], s.wz[b] }, { s.nx[k], s.ny[k], s.nz[k] }, { s.fx[k], s.fy[k], s.fz[k] }, s.r[a], s.r[b], s.ks[k] };
		const auto o = contact<Branches>(q, s);
		s.fx[k] = o.ft.x, s.fy[k] = o.ft.y, s.fz[k] = o.ft.z, s.ks[k] = o.ks, s.sliding[k] = o.sliding;
		s.nx[k] = o.n.x, s.ny[k] = o.n.y, s.nz[k] = o.n.z;
		add(s, a, o.force.x, o.force.y, o.force.z, 1, false);
		add(s, b, o.force.x, o.force.y, o.force.z, -1, false);
		add(s, a, o.torque1.x, o.torque1.y, o.torque1.z, 1, true);
		add(s, b, o.torque2.x, o.torque2.y, o.torque2.z, 1, true);
	}
}

inline v4d gather(const std::vector<double>& v, const int* i) { return v4d { v[i[0]], v[i[1]], v[i[2]], v[i[3]] }; }
inline v4d load(const std::vector<double>& v, int k)
{
	v4d x;
	std::memcpy(&x, &v[k], sizeof x);
	return x;
}
inline void store(std::vector<double>& v, int k, v4d x) { std::memcpy(&v[k], &x, sizeof x); }

void passLanes(Scene& s)
{
	for (int k = 0; k + 4 <= s.pairs; k += 4) { // main() takes a multiple of 4
		const int* a = &s.id1[k];
		const int* b = &s.id2[k];
		Pair<v4d>  q { { gather(s.px, a), gather(s.py, a), gather(s.pz, a) },
			       { gather(s.px, b) + load(s.sx, k), gather(s.py, b) + load(s.sy, k), gather(s.pz, b) + load(s.sz, k) },
			       { gather(s.vx, a), gather(s.vy, a), gather(s.vz, a) }, { gather(s.vx, b), gather(s.vy, b), gather(s.vz, b) },
			       { gather(s.wx, a), gather(s.wy, a), gather(s.wz, a) }, { gather(s.wx, b), gather(s.wy, b), gather(s.wz, b) },
			       { load(s.nx, k), load(s.ny, k), load(s.nz, k) }, { load(s.fx, k), load(s.fy, k), load(s.fz, k) },
			       gather(s.r, a), gather(s.r, b), load(s.ks, k) };
		const auto o = contact<false>(q, s);
		store(s.fx, k, o.ft.x), store(s.fy, k, o.ft.y), store(s.fz, k, o.ft.z), store(s.ks, k, o.ks), store(s.sliding, k, o.sliding);
		store(s.nx, k, o.n.x), store(s.ny, k, o.n.y), store(s.nz, k, o.n.z);
		for (int j = 0; j < 4; j++) { // the sums in table order, as one pair at a time
			add(s, a[j], o.force.x[j], o.force.y[j], o.force.z[j], 1, false);
			add(s, b[j], o.force.x[j], o.force.y[j], o.force.z[j], -1, false);
			add(s, a[j], o.torque1.x[j], o.torque1.y[j], o.torque1.z[j], 1, true);
			add(s, b[j], o.torque2.x[j], o.torque2.y[j], o.torque2.z[j], 1, true);
		}
	}
}

Scene makeScene(int n, int pairs, unsigned seed)
{
	Scene        s;
	std::mt19937 g(seed);
	auto         u = [&g](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); };
	s.n = n, s.pairs = pairs;
	for (auto* v : { &s.px, &s.py, &s.pz, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz, &s.r, &s.Fx, &s.Fy, &s.Fz, &s.Tx, &s.Ty, &s.Tz })
		v->assign(n, 0);
	const double side = std::cbrt(n / 0.6 * 0.5236);
	for (int i = 0; i < n; i++) {
		s.px[i] = u(0, side), s.py[i] = u(0, side), s.pz[i] = u(0, side), s.r[i] = 0.5;
		s.vx[i] = u(-0.1, 0.1), s.vy[i] = u(-0.1, 0.1), s.vz[i] = u(-0.1, 0.1);
		s.wx[i] = u(-0.2, 0.2), s.wy[i] = u(-0.2, 0.2), s.wz[i] = u(-0.2, 0.2);
	}
	for (auto* v : { &s.sx, &s.sy, &s.sz, &s.fx, &s.fy, &s.fz, &s.ks, &s.nx, &s.ny, &s.nz, &s.sliding }) v->assign(pairs, 0);
	s.id1.resize(pairs), s.id2.resize(pairs);
	for (int k = 0; k < pairs; k++) {
		const int a = k % n, b = (a + 1 + int(u(0, n - 1))) % n; // partners at random, as a packing's ids are
		s.id1[k] = std::min(a, b), s.id2[k] = std::max(a, b);
		// the contact vector: a random direction, overlap up to 0.5 % of a diameter
		double dx = u(-1, 1), dy = u(-1, 1), dz = u(-1, 1), len = std::sqrt(dx * dx + dy * dy + dz * dz);
		const double gap = 1 - u(0, 5e-3);
		dx *= gap / len, dy *= gap / len, dz *= gap / len;
		const int i = s.id1[k], j = s.id2[k];
		s.sx[k] = dx - (s.px[j] - s.px[i]), s.sy[k] = dy - (s.py[j] - s.py[i]), s.sz[k] = dz - (s.pz[j] - s.pz[i]);
		s.nx[k] = dx / gap, s.ny[k] = dy / gap, s.nz[k] = dz / gap;
		// a tangential force near the Coulomb limit: some pairs slide this step, most do not
		const double pen = 1 - gap, limit = s.tanPhi * s.kno * pen * std::sqrt(pen);
		double       tx = u(-1, 1), ty = u(-1, 1), tz = u(-1, 1);
		const double tn = (tx * s.nx[k] + ty * s.ny[k] + tz * s.nz[k]);
		tx -= tn * s.nx[k], ty -= tn * s.ny[k], tz -= tn * s.nz[k];
		const double tl = std::sqrt(tx * tx + ty * ty + tz * tz), mag = limit * u(0.3, 1.02);
		s.fx[k] = tx * mag / tl, s.fy[k] = ty * mag / tl, s.fz[k] = tz * mag / tl;
		s.ks[k] = s.kso * std::sqrt(pen * u(0.98, 1.02)); // loading or unloading
	}
	return s;
}

double nsPerPair(void (*pass)(Scene&), Scene& s, const Scene& start, int passes)
{
	double best = 1e30;
	for (int p = 0; p < passes; p++) {
		s.fx = start.fx, s.fy = start.fy, s.fz = start.fz, s.ks = start.ks, s.nx = start.nx, s.ny = start.ny, s.nz = start.nz;
		const auto t0 = std::chrono::steady_clock::now();
		pass(s);
		const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / s.pairs;
		best = std::min(best, ns);
	}
	return best;
}

bool same(const Scene& a, const Scene& b)
{
	for (auto m : { &Scene::Fx, &Scene::Fy, &Scene::Fz, &Scene::Tx, &Scene::Ty, &Scene::Tz, &Scene::fx, &Scene::fy, &Scene::fz, &Scene::ks, &Scene::nx,
	                &Scene::ny, &Scene::nz, &Scene::sliding })
		if (std::memcmp((a.*m).data(), (b.*m).data(), (a.*m).size() * sizeof(double))) return false;
	return true;
}

double median(std::vector<double> v)
{
	std::sort(v.begin(), v.end());
	return v[v.size() / 2];
}

int main(int argc, char** argv)
{
	const int n = argc > 1 ? std::atoi(argv[1]) : 4000, pairs = argc > 2 ? std::atoi(argv[2]) : 8616, rounds = argc > 3 ? std::atoi(argv[3]) : 9;
	if (pairs % 4) return std::fprintf(stderr, "pairs: a multiple of 4\n"), 2;
	const Scene start = makeScene(n, pairs, 7);
	Scene       a = start, b = start, c = start;
	passOne<true>(a), passOne<false>(b), passLanes(c);
	double slid = 0;
	for (double x : a.sliding) slid += x;
	const bool agree = same(a, b) && same(a, c);
#if defined(__FMA__)
	const char* isa = "AVX2 with FMA (contracted: not the plugin's arithmetic)";
#elif defined(__AVX__)
	const char* isa = "AVX2, no FMA";
#else
	const char* isa = "x86-64 baseline (SSE2)";
#endif
	std::printf("%s: %d bodies, %d touching pairs (%.0f%% sliding); the three agree bit for bit: %s\n", isa, n, pairs, 100 * slid / pairs,
	            agree ? "yes" : "NO");
	std::vector<double> tb, ts, tl;
	for (int r = 0; r < rounds; r++) { // interleaved: the host's drift falls on all three
		tb.push_back(nsPerPair(passOne<true>, a, start, 5));
		ts.push_back(nsPerPair(passOne<false>, b, start, 5));
		tl.push_back(nsPerPair(passLanes, c, start, 5));
	}
	std::vector<double> rs, rl;
	for (int r = 0; r < rounds; r++) rs.push_back(tb[r] / ts[r]), rl.push_back(tb[r] / tl[r]);
	std::printf("ns per pair, median of %d rounds: branches %.1f, selects %.1f, lanes %.1f\n", rounds, median(tb), median(ts), median(tl));
	std::printf("speed against branches: selects %.2fx (%.2f-%.2f), lanes %.2fx (%.2f-%.2f)\n", median(rs), *std::min_element(rs.begin(), rs.end()),
	            *std::max_element(rs.begin(), rs.end()), median(rl), *std::min_element(rl.begin(), rl.end()), *std::max_element(rl.begin(), rl.end()));
	return agree ? 0 : 1;
}
