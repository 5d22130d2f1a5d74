// Four persisting contacts of PendularLoop's table at once, in AVX2 lanes: the arithmetic of
// pendular::currentGeometry, addFrameRotation and pairLaw for a pair that touched last step and touches now
// (no contact made or ended, no bridge made, no energy tracking), operation for operation,
// so that each lane's numbers are the one-pair route's bit for bit. No FMA: a contracted
// multiply-add rounds once where the one-pair route rounds twice. `make bench-lanes`
// measured the kernel at 1.8-2x one pair at a time; with two doubles a register (x86-64's
// baseline) it does not pay, so the lanes run only where the CPU has AVX2.
#pragma once

#include "BridgeForceModels.hpp"
#include "PairTable.hpp"
#include "PendularCapillary.hpp"

#include <type_traits>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define PENDULAR_LANES 1
#include <immintrin.h>
#endif

namespace yade {
namespace pendular {
	namespace lanes {

		// Whether this machine runs the lanes: x86-64 with AVX2, Real a double.
		inline bool available()
		{
#ifdef PENDULAR_LANES
			if constexpr (!std::is_same<Real, double>::value) return false;
			static const bool avx2 = __builtin_cpu_supports("avx2");
			return avx2;
#else
			return false;
#endif
		}

		using PairForces = Law2_ScGeom_CapillaryHertzPhys_Pendular::PairForces;

		// A contact as the lanes take it: its state and bodies, its periodic shift, where its forces go.
		template <class S> struct Contact {
			S*              state;
			const BodySlot* b1;
			const BodySlot* b2;
			Vector3r        shift2, shiftVel;
			bool            across;
			PairForces*     out;
		};

#ifdef PENDULAR_LANES
#define PENDULAR_LANE inline __attribute__((always_inline, target("avx2")))
		typedef double v4d __attribute__((vector_size(32)));
		struct V {
			v4d x, y, z;
		};
		PENDULAR_LANE V    operator+(V a, V b) { return { a.x + b.x, a.y + b.y, a.z + b.z }; }
		PENDULAR_LANE V    operator-(V a, V b) { return { a.x - b.x, a.y - b.y, a.z - b.z }; }
		PENDULAR_LANE V    operator-(V a) { return { -a.x, -a.y, -a.z }; }
		PENDULAR_LANE V    operator*(v4d s, V a) { return { s * a.x, s * a.y, s * a.z }; }
		PENDULAR_LANE V    operator*(V a, v4d s) { return { a.x * s, a.y * s, a.z * s }; }
		PENDULAR_LANE V    operator/(V a, v4d s) { return { a.x / s, a.y / s, a.z / s }; }
		PENDULAR_LANE v4d  dot(V a, V b) { return a.x * b.x + (a.y * b.y + a.z * b.z); } // Eigen's order (its unrolled sum halves: x + (y + z))
		PENDULAR_LANE V    cross(V a, V b) { return { a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x }; }
		PENDULAR_LANE v4d  root(v4d a) { return v4d(_mm256_sqrt_pd(__m256d(a))); }
		PENDULAR_LANE v4d  larger(v4d a, v4d b) { return a < b ? b : a; } // std::max's order
		template <class F> PENDULAR_LANE v4d lane(F f) { return v4d { f(0), f(1), f(2), f(3) }; }
		template <class F> PENDULAR_LANE V   lanes3(F f) { return { lane([&](int j) { return f(j)[0]; }), lane([&](int j) { return f(j)[1]; }), lane([&](int j) { return f(j)[2]; }) }; }

		// The four contacts' geometry and law (Ig2_Sphere_Sphere_ScGeom with
		// avoidGranularRatcheting): for each lane that touches now, its state is updated and
		// its forces written to its out, as currentGeometry, addFrameRotation and pairLaw would; the bits of the lanes
		// that do not touch (their pairs go one at a time) are returned, their state untouched.
		template <class S> __attribute__((target("avx2"))) int four(const Contact<S> (&c)[4], Real dtReal)
		{
			const v4d dt  = v4d {} + dtReal;
			const V   p1  = lanes3([&](int j) -> const Vector3r& { return c[j].b1->position; });
			const V   p2  = lanes3([&](int j) -> const Vector3r& { return c[j].b2->position; })
			              + lanes3([&](int j) -> const Vector3r& { return c[j].shift2; });
			const V   v1  = lanes3([&](int j) -> const Vector3r& { return c[j].b1->velocity; });
			const V   v2  = lanes3([&](int j) -> const Vector3r& { return c[j].b2->velocity; });
			const V   w1  = lanes3([&](int j) -> const Vector3r& { return c[j].b1->angularVelocity; });
			const V   w2  = lanes3([&](int j) -> const Vector3r& { return c[j].b2->angularVelocity; });
			const V   sv  = lanes3([&](int j) -> const Vector3r& { return c[j].shiftVel; });
			const V   n0  = lanes3([&](int j) -> const Vector3r& { return c[j].state->normal; });
			V         ft  = lanes3([&](int j) -> const Vector3r& { return c[j].state->shearForce; });
			const v4d r1  = lane([&](int j) { return c[j].b1->radius; });
			const v4d r2  = lane([&](int j) { return c[j].b2->radius; });
			const v4d ks  = lane([&](int j) { return c[j].state->ks; });
			const v4d kno = lane([&](int j) { return constantsOf(*c[j].state).kno; });
			const v4d kso = lane([&](int j) { return constantsOf(*c[j].state).kso; });
			const v4d tan = lane([&](int j) { return constantsOf(*c[j].state).tangensOfFrictionAngle; });
			const v4d zeta = lane([&](int j) { return constantsOf(*c[j].state).dampingRatio; });
			const v4d mass = lane([&](int j) { return constantsOf(*c[j].state).reducedMass; });
			const v4d one  = v4d {} + 1.0, zero = v4d {};

			// currentGeometry, then addFrameRotation
			const V   d     = p2 - p1;
			const v4d norm  = root(dot(d, d));
			const V   n     = d / norm;
			const v4d pen   = r1 + r2 - norm;
			const v4d alpha = (r1 + r2) / (r1 + r2 - pen);
			V         rv    = (v2 - v1) * alpha + cross(w2, (-r2) * n) - cross(w1, r1 * n);
			rv              = rv + alpha * sv;
			rv              = rv - dot(n, rv) * n;
			const V   du    = rv * dt;
			const V   axis  = cross(n0, n);
			const v4d angle = dt * 0.5 * dot(n0, w1 + w2);
			const V   twist = angle * n0;
			ft              = ft - cross(ft, axis);
			ft              = ft - cross(ft, twist);

			// pairLaw, touching: Hertz, Mindlin (updateTangentialForce), damping
			const v4d sq    = root(pen);
			const v4d fe    = kno * pen * sq;
			const v4d kn    = 1.5 * kno * sq;
			const v4d ksNew = kso * sq;
			ft              = ft * (ksNew < ks ? ksNew / ks : one);
			ft              = ft - ksNew * du;
			const v4d limit = tan * fe;
			const v4d f2    = dot(ft, ft);
			const auto within = f2 <= limit * limit;
			ft                = ft * (within ? one : limit / root(f2));
			V         v       = v2 - v1;
			const auto across = lane([&](int j) { return c[j].across ? 1.0 : 0.0; }) > zero;
			v                 = { across ? v.x + sv.x : v.x, across ? v.y + sv.y : v.y, across ? v.z + sv.z : v.z };
			const v4d vApproach = -dot(n, v);
			const v4d fvOld     = lane([&](int j) { return c[j].state->fViscous; });
			const v4d fv        = zeta > zero ? larger(2 * zeta * root(mass * kn) * vApproach, -fe) : fvOld;

			int missed = 0;
			for (int j = 0; j < 4; j++) {
				if (!(pen[j] >= 0)) { // parted: the one-pair route ends the contact
					missed |= 1 << j;
					continue;
				}
				S&   s   = *c[j].state;
				Real cap = 0;
				if constexpr (HasBridge<S>::value) {
					const auto& k = constantsOf(s);
					if (k.wet) s.fCap = bridgeForce(k.forceModel, math::max(-pen[j], Real(0)), k.coefs());
					cap = s.fCap;
				}
				const Vector3r nj(n.x[j], n.y[j], n.z[j]), fj(ft.x[j], ft.y[j], ft.z[j]);
				s.normal     = nj;
				s.shearForce = fj;
				s.fElastic   = fe[j];
				s.kn         = kn[j];
				s.ks         = ksNew[j];
				s.fViscous   = fv[j];
				s.isSliding  = !within[j];
				const Vector3r normalForce = (s.fElastic + s.fViscous + cap) * nj;
				PairForces&    out         = *c[j].out;
				out.force                  = -normalForce - fj;
				out.torque1                = (c[j].b1->radius - 0.5 * pen[j]) * nj.cross(out.force);
				out.torque2                = (c[j].b2->radius - 0.5 * pen[j]) * nj.cross(out.force);
				out.torques                = true;
			}
			return missed;
		}
#undef PENDULAR_LANE
#endif

		// four() where it is built (x86-64, Real a double); elsewhere every lane is missed.
		template <class S> int run(const Contact<S> (&c)[4], Real dt)
		{
#ifdef PENDULAR_LANES
			if constexpr (std::is_same<Real, double>::value) return four(c, dt);
#endif
			return 0xf;
		}

	} // namespace lanes
} // namespace pendular
} // namespace yade
