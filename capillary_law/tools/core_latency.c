/* Core-to-core latency, for bench-shear: two threads pinned to two CPUs hand a counter in one
 * cache line back and forth; half the round trip is what a line written by one core costs the
 * other to read. bench-shear prints it beside the two-thread speed-ups, for comparing machines
 * (2026-12-22 on this project's machine: about 280 ns one way, where published figures for
 * two cores of one Zen 3 CCX are 20-30 ns; there, keeping the threads' data apart did not
 * change the speed-up: docs/speed.md).
 * Usage: core_latency [CPU_A CPU_B [ROUNDS]]; prints the one-way latency in ns. */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static _Alignas(64) atomic_long turn;
static long rounds = 1000000;

static int pin(int cpu)
{
	cpu_set_t set;
	CPU_ZERO(&set);
	CPU_SET(cpu, &set);
	return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

static void* answer(void* cpu)
{
	pin(*(int*)cpu); // main checked that it can
	for (long i = 0; i < rounds; i++) {
		while (atomic_load_explicit(&turn, memory_order_acquire) != 2 * i + 1) {}
		atomic_store_explicit(&turn, 2 * i + 2, memory_order_release);
	}
	return 0;
}

int main(int argc, char** argv)
{
	int a = argc > 2 ? atoi(argv[1]) : 0, b = argc > 2 ? atoi(argv[2]) : 1;
	if (argc > 3) rounds = atol(argv[3]);
	if (pin(b) || pin(a)) { // both, before a thread waits on the other
		fprintf(stderr, "core_latency: cannot run on CPUs %d and %d\n", a, b);
		return 2;
	}
	pthread_t other;
	pthread_create(&other, 0, answer, &b);
	struct timespec t0, t1;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	for (long i = 0; i < rounds; i++) {
		atomic_store_explicit(&turn, 2 * i + 1, memory_order_release);
		while (atomic_load_explicit(&turn, memory_order_acquire) != 2 * i + 2) {}
	}
	clock_gettime(CLOCK_MONOTONIC, &t1);
	pthread_join(other, 0);
	const double s = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
	printf("%.1f\n", s / rounds * 1e9 / 2);
	return 0;
}
