/* Counts the OpenMP parallel regions a process starts (each ends in a barrier), for
 * bench-shear's "parallel regions per step": preloaded (LD_PRELOAD), it stands in front of
 * libgomp's entry points for `#pragma omp parallel` (and `parallel for` with a schedule) and
 * passes every call on. omp_regions_count() reads the count (ctypes.CDLL(None)). */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdatomic.h>

static atomic_long count;

long omp_regions_count(void) { return atomic_load(&count); }

typedef void (*Body)(void*);

void GOMP_parallel(Body fn, void* data, unsigned n, unsigned flags)
{
	static void (*real)(Body, void*, unsigned, unsigned);
	if (!real) real = dlsym(RTLD_NEXT, "GOMP_parallel");
	atomic_fetch_add(&count, 1);
	real(fn, data, n, flags);
}

#define LOOP(name)                                                                                                             \
	void name(Body fn, void* data, unsigned n, long start, long end, long incr, long chunk, unsigned flags)                \
	{                                                                                                                      \
		static void (*real)(Body, void*, unsigned, long, long, long, long, unsigned);                                  \
		if (!real) real = dlsym(RTLD_NEXT, #name);                                                                      \
		atomic_fetch_add(&count, 1);                                                                                   \
		real(fn, data, n, start, end, incr, chunk, flags);                                                              \
	}
LOOP(GOMP_parallel_loop_static)
LOOP(GOMP_parallel_loop_dynamic)
LOOP(GOMP_parallel_loop_guided)
LOOP(GOMP_parallel_loop_nonmonotonic_dynamic)
LOOP(GOMP_parallel_loop_nonmonotonic_guided)

void GOMP_parallel_loop_runtime(Body fn, void* data, unsigned n, long start, long end, long incr, unsigned flags)
{
	static void (*real)(Body, void*, unsigned, long, long, long, unsigned);
	if (!real) real = dlsym(RTLD_NEXT, "GOMP_parallel_loop_runtime");
	atomic_fetch_add(&count, 1);
	real(fn, data, n, start, end, incr, flags);
}
