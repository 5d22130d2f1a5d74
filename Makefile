# Every target runs through capillary_law/yade-env, which sets up YADE 2025.2.0
# (host or Debian 13 root) and builds the plugin when needed.
YADE_ENV := capillary_law/yade-env
PYTEST_ARGS ?=

.PHONY: help test test-fast image stop-coverage reference-data reference-report stop-replay campaign-save campaign-restore finite-size finite-size-report test-slurm slurm-up slurm-down tls-check own-yade-source card-demo quasistatic-local quasistatic-replicas step-scan step-scan-impact omp-regions core-latency bench-agreement demo batch sweep study study-local stability stability-impact accuracy profile bench-lammps bench-lanes bench-instructions bench-sweep check-table demo-batch demo-pair report bench-analysis bench-law bench-shear servo-check servo-steady setup clean


# Every target with its line (the "## ..." beside each rule).
help:
	@awk -F':[^#]*## ' '/^[a-zA-Z0-9_-]+:.*## /{printf "  %-22s %s\n", $$1, $$2}' $(firstword $(MAKEFILE_LIST))

# Every test (what CI runs). test-fast: those not marked slow, well under two minutes, for
# daily work; the YADE-free ones run under the host's python3 when it has the analysis
# packages, the rest (and all of them otherwise) inside the YADE environment.
HOST_PYTHON_OK := $(shell python3 -c 'import numpy, pandas, scipy, matplotlib, h5py' 2>/dev/null && echo yes)
test:  ## every test (what CI runs; about 45 min on two cores once set up)
	$(YADE_ENV) --try-with $(SLURM_PACKAGES),$(ROOTLESS_PACKAGES) python3 -m pytest -q tests $(PYTEST_ARGS)

test-fast:  ## the tests not marked slow (about 1.5 min)
ifeq ($(HOST_PYTHON_OK),yes)
	python3 -m pytest -q -m "not slow and not yade" tests $(PYTEST_ARGS)
	$(YADE_ENV) python3 -m pytest -q -m "not slow and yade" tests $(PYTEST_ARGS)
else
	$(YADE_ENV) python3 -m pytest -q -m "not slow" tests $(PYTEST_ARGS)
endif

demo:  ## 400 wet grains sheared to steady state: summary and report in results/demo
	$(YADE_ENV) python3 -m yade_scripts.cli.demo_shear

# A parameter table through yade-batch: checked first (nothing starts on a bad line), one
# run folder per line under OUT, then OUT/summary.csv. make batch TABLE=my.table OUT=results/mine
TABLE ?= yade_scripts/tables/demo_batch.table
OUT ?= results/batch
batch:  ## TABLE=... OUT=...: a parameter table through yade-batch, then OUT/summary.csv
	$(YADE_ENV) python3 -m yade_scripts.cli.check_table $(TABLE)
	mkdir -p $(OUT)  # yade-batch does not create the folder of its logs
	WETGRAN_BATCH_OUT=$(OUT) $(YADE_ENV) yade-batch --log '$(OUT)/@.log' $(TABLE) yade_scripts/cli/batch_job.py
	$(YADE_ENV) python3 -m yade_scripts.cli.collect $(OUT)

# The same table through the Dask sweep (local cluster, one worker per core, by default;
# stop it with Ctrl-C and start it again: it finishes what is missing). SWEEP_ARGS: e.g.
# --scheduler ADDRESS, --cluster slurm --jobs 20, --dashboard.
SWEEP_ARGS ?=
sweep:  ## TABLE=... OUT=... [SWEEP_ARGS=...]: a table through the Dask sweep
	$(YADE_ENV) python3 -m yade_scripts.sweep $(TABLE) --out $(OUT) $(SWEEP_ARGS)

# 8 identical small runs through the sweep and through yade-batch, interleaved: wall time,
# core use, overhead per run (~6 min on two cores).
bench-sweep:  ## 8 small runs through the sweep and through yade-batch, alternated
	$(YADE_ENV) python3 -m yade_scripts.bench.sweep

check-table:  ## TABLE=...: every problem of every line of a table
	$(YADE_ENV) python3 -m yade_scripts.cli.check_table $(TABLE)

# 16 runs (N = 256; P* = inf, 1, 2, 5; I = 0.0316 ... 0.316) through yade-batch, then the
# batch report with the fits of Eq. 10 and the yield locus (~10 min on two cores).
# A material card (physical units) -> runs -> a report in kPa and degrees beside the
# example's illustrative data: 3 runs at N = 256, I = 0.1, a few minutes on 2 cores.
CARD ?= yade_scripts/tables/glass_beads_water.card.toml
CARD_DATA ?= yade_scripts/tables/glass_beads_water.data.csv
CARD_OUT ?= results/card-demo
card-demo:  ## the example material card (glass beads, water, 1-20 kPa): table, sweep, report
	$(YADE_ENV) python3 -m yade_scripts.cli.card $(CARD) --out $(CARD_OUT)
	$(YADE_ENV) python3 -m yade_scripts.sweep $(CARD_OUT)/card.table --out $(CARD_OUT) --workers 2
	$(YADE_ENV) python3 -m analysis report $(CARD_OUT) --data $(CARD_DATA)

demo-batch:  ## 16 small runs through yade-batch, then their report
	$(MAKE) batch TABLE=yade_scripts/tables/demo_batch.table OUT=results/demo-batch
	$(YADE_ENV) python3 -m analysis report results/demo-batch

# The analysis report of a run or batch folder: make report RUN=results/demo
RUN ?= results/demo
report:  ## RUN=DIR: the report of a run or batch folder
	$(YADE_ENV) python3 -m analysis report $(RUN)

demo-pair:  ## two wet grains: the force against Eq. 4
	$(YADE_ENV) python3 -m yade_scripts.cli.demo_pair

# Seconds per snapshot of each measurement at N = 8000 (synthetic snapshots), then the whole
# run report of a synthetic 100-snapshot N = 8000 run, HDF5 against CSV snapshots (~5 min).
bench-analysis:  ## seconds per snapshot of each measurement at N = 8000
	$(YADE_ENV) python3 -m analysis.bench

# Long: prepares and shears N = 4000 once (cached in results/bench-law/), then times 4 laws x 2
# thread counts in 3 rounds alternating the thread count (QUICK=1: N = 1000, short).
bench-law:  ## the contact law's cost against YADE's stock laws
	$(YADE_ENV) python3 -m yade_scripts.bench.law $(if $(QUICK),--quick)

# Driver speed (servo, recording, collider) on the same N = 4000 state, dry and wet, I = 0.1 and 1e-3.
bench-shear: omp-regions core-latency  ## the driver's speed: fast and generic loop, 1 and 2 threads, N = 4000
	$(YADE_ENV) python3 -m yade_scripts.bench.shear $(if $(QUICK),--quick)

# The fast route against the generic one on a run's numbers: mu*, Phi, z_c with error bars,
# N = 1000, P* = 1, I = 0.1, strain 6 (one thread, ~2 min).
bench-agreement:  ## the fast loop against the generic route, step for step
	OMP_NUM_THREADS=1 $(YADE_ENV) python3 -m yade_scripts.bench.agreement

# The preloaded counter of OpenMP parallel regions bench-shear reads (regions per step).
omp-regions:  ## the parallel regions a fast step opens
	$(YADE_ENV) gcc -O2 -shared -fPIC -o capillary_law/tools/omp_regions.so capillary_law/tools/omp_regions.c -ldl

# What a cache line written by one core costs the other to read (bench-shear prints it beside
# the two-thread speed-ups, to compare machines).
core-latency:  ## the core-to-core latency, one way (CPUs 0 and 1)
	$(YADE_ENV) gcc -O2 -pthread -o capillary_law/tools/core_latency capillary_law/tools/core_latency.c
	$(YADE_ENV) capillary_law/tools/core_latency

# PendularLoop's lanes on and off, dry and wet, N = 4000, I = 0.1, one thread (QUICK=1: N = 1000).
bench-lanes:  ## the step with persisting contacts four at a time (AVX2 lanes) and one at a time
	$(YADE_ENV) python3 -m yade_scripts.bench.lanes $(if $(QUICK),--quick)

# The instructions a step costs, per engine (callgrind: exact, where the host's speed drifts),
# dry and wet, I = 0.1 and 1e-3, N = 4000, one thread (~18 min on two cores here). Installs valgrind into the root on first use.
bench-instructions:  ## instructions a step, per engine, by callgrind
	OMP_NUM_THREADS=1 $(YADE_ENV) --with valgrind python3 -m yade_scripts.bench.instructions $(if $(QUICK),--quick)

# The peer: the same dry sheared N = 4000 packing in LAMMPS (pair granular) and here, one thread,
# interleaved; microseconds per grain-step. Installs Debian's lammps into the YADE root on first use.
bench-lammps:  ## the same dry packing in LAMMPS and here
	$(YADE_ENV) --with lammps python3 -m yade_scripts.bench.lammps $(if $(QUICK),--quick)

# Where a wet N = 4000 step goes, one thread: perf samples sorted into the parts of a step, and
# YADE's engine timing (PROFILE_N, PROFILE_STEPS): results/profile/profile.md. Installs linux-perf
# into the YADE root on first use.
profile:  ## where a wet N = 4000 step goes, by perf samples
	OMP_NUM_THREADS=1 $(YADE_ENV) --with linux-perf python3 -m yade_scripts.bench.profile

# The stress feedback over I = 1e-4 ... 0.562 and P* = 0.1 ... inf (short stretches, N = 256).
servo-check:  ## the stress feedback over I and P*, short stretches
	$(YADE_ENV) python3 -m yade_scripts.bench.servo_check

# The feedback at steady state where servo-check only sees the start: I = 0.01 (dry, P* = 1,
# 0.1), I = 0.1 and 0.562 at P* = 0.1, N = 256, strains 5-10 (~15 min on two cores).
# results/servo-steady/summary.csv: err22 is the mean relative sigma_22 error.
servo-steady:  ## the stress feedback at steady state (about 15 min)
	$(MAKE) batch TABLE=yade_scripts/tables/servo_steady.table OUT=results/servo-steady

# The study (yade_scripts/core/study.py): study-local runs 16 of its points here through the
# sweep (N = 4000, I = 0.1 ... 0.562, P* = 1, 2, 5, inf; about an hour on two cores;
# stop it with Ctrl-C, start it again to go on), then its report. make study TABLE=... OUT=...
# SWEEP_ARGS="--cluster slurm --jobs 40" runs the whole grid (or any table) on a cluster.
# STUDY_UNITS: the grain and liquid of the report's geomechanics section. Each P* (and each
# variant) runs as a chain down in I, every run from the state of the one above
# (STUDY_CONTINUATION= runs every line from a fresh packing).
STUDY_CONTINUATION ?= --continuation
STUDY_UNITS ?= --diameter 1e-4 --surface-tension 0.073 --young 70e9
given = $(filter command line environment,$(origin $(1)))
STUDY_TABLE = $(if $(call given,TABLE),$(TABLE),yade_scripts/tables/study.table)
STUDY_OUT = $(if $(call given,OUT),$(OUT),results/study)
study-local:  ## 16 of the study's state points here, then the study report (about 1 h)
	$(MAKE) study TABLE=yade_scripts/tables/study_local.table OUT=results/study-local

# The quasistatic limit here: one chain per P* = 1 and dry (N = 1000) from I = 0.1 down to
# 3.16e-3 with the study's targets, each run from the state of the one above; the replicas'
# table adds I = 1e-3 as 5 chains per P* (the replicas: a state point's error from their scatter). Resumable (Ctrl-C, start again). Print the cost
# first: capillary_law/yade-env python3 -m yade_scripts.cli.plan TABLE --cores 2 --continuation
quasistatic-local:  ## one chain per P* = 1 and dry, I = 0.1 down to 3.16e-3 (N = 1000)
	$(MAKE) study TABLE=yade_scripts/tables/quasistatic_local.table OUT=results/quasistatic-local
quasistatic-replicas:  ## 5 chains per P* = 1, 0.436 and dry, I = 0.1 down to 1e-3 (N = 1000)
	$(MAKE) study TABLE=yade_scripts/tables/quasistatic_replicas.table OUT=results/quasistatic-replicas

# The quasistatic replicas the repository keeps (yade_scripts/core/reference.py: finished runs'
# params, summaries and compressed time series): reference-data copies them from REFERENCE_FROM
# (a sweep folder, under this checkout); reference-report rebuilds their study report and
# figures from the kept copy alone, into results/reference-report.
REFERENCE_FROM ?= results/quasistatic-replicas
REFERENCE_COMMIT ?= $(shell git rev-parse --short HEAD)
REFERENCE = analysis/reference/quasistatic-replicas
# A campaign's whole table (a sweep run on part of it, one level first, leaves only that part
# in its own copy): the table kept beside its runs, and whose chains keep their states.
campaign_table = yade_scripts/tables/$(subst -,_,$(1)).table
table_option = $(if $(wildcard $(1)),--table $(1))
REFERENCE_TABLE ?= $(call campaign_table,$(notdir $(REFERENCE)))
# The commit string reaches the recipes' shell through the environment, so that any text
# (apostrophes and quotes included) passes as it is written.
reference-data campaign-save: export REFERENCE_COMMIT := $(REFERENCE_COMMIT)
reference-data:  ## finished replicas copied into analysis/reference (REFERENCE_FROM=..., REFERENCE_COMMIT=..., REFERENCE_TABLE=...)
	$(YADE_ENV) python3 -m yade_scripts.cli.reference $(REFERENCE_FROM) $(REFERENCE) --commit "$$REFERENCE_COMMIT" $(call table_option,$(REFERENCE_TABLE))
stop-replay:  ## the stop of this checkout replayed on analysis/reference's replicas, with their chi-square
	OMP_NUM_THREADS=1 $(YADE_ENV) python3 -m analysis stop-replay $(REFERENCE) --out results/stop-replay
reference-report:  ## the study report of analysis/reference, into results/reference-report
	$(YADE_ENV) python3 -m analysis study $(REFERENCE) --out results/reference-report $(STUDY_UNITS)

# A campaign across machines (a session may end on one and go on on another): campaign-save
# keeps the finished runs of results/CAMPAIGN in analysis/reference/CAMPAIGN, with the
# checkpoints its unfinished chains continue from (commit them); campaign-restore puts them
# back into results/CAMPAIGN on a fresh clone, where the campaign's make target goes on.
CAMPAIGN ?= finite-size
# The chains it keeps states for are those of the campaign's whole table (CAMPAIGN_TABLE), so
# that a sweep run on part of it (e.g. its lines down to one I) still leaves their heads.
CAMPAIGN_TABLE ?= $(call campaign_table,$(CAMPAIGN))
campaign-save:  ## CAMPAIGN=finite-size|quasistatic-replicas: finished runs and chain states kept in analysis/reference
	$(YADE_ENV) python3 -m yade_scripts.cli.reference results/$(CAMPAIGN) analysis/reference/$(CAMPAIGN) --states --commit "$$REFERENCE_COMMIT" $(call table_option,$(CAMPAIGN_TABLE))
campaign-restore:  ## CAMPAIGN=...: analysis/reference/CAMPAIGN put back into results/CAMPAIGN to go on
	$(YADE_ENV) python3 -m yade_scripts.cli.reference results/$(CAMPAIGN) analysis/reference/$(CAMPAIGN) --restore

# Finite size (MODEL.md, "Finite size"): the replicas' chains at N = 500 and 2000 down to
# I = 0.01 (yade_scripts/core/study.py: about 5 CPU hours, resumable), and the report that
# pools them with the N = 1000 replicas the repository keeps: mu* and Phi against 1/N.
finite-size:  ## 5 chains per P* = 1 and dry at N = 500 and 2000, I = 0.1 down to 0.01
	$(MAKE) study TABLE=yade_scripts/tables/finite_size.table OUT=results/finite-size
finite-size-report:  ## mu* and Phi against N: results/finite-size with the N = 1000 reference
	$(YADE_ENV) python3 -m analysis finite-size results/finite-size $(REFERENCE) --out results/finite-size-report

# How often the error-target stop's reported errors cover the truth: synthetic series of
# known mean through the stop as a run applies it (analysis.stop_coverage), SERIES per case,
# one single-threaded process per case on WORKERS cores: results/stop-coverage/report.md
# (1000 series on 2 cores: ~8 min).
SERIES ?= 1000
WORKERS ?= 1
stop-coverage:  ## coverage of the error-target stop on synthetic series (SERIES, WORKERS)
	OMP_NUM_THREADS=1 $(YADE_ENV) python3 -m analysis stop-coverage --series $(SERIES) --workers $(WORKERS)

# The time step against the study's targets (MODEL.md section 6), at N = 1000, P* = 1 and dry,
# from the chains of make quasistatic-local (run it first), one thread per scan (make -j2 on
# two cores), resumable, reports in results/step-scan/<P*>-I<I>/report.md:
# * I = 0.562, after a lead-in of 2 strains from I = 0.1: the collision limit halved, as it
#   is, doubled and off (factor 0.1 alone);
# * I = 0.01, from the chains' steady states: factors 0.05 (the reference) to 0.3, no collision
#   limit; STEP_SCAN_STRAIN extends the runs (36: about 1.5 CPU hours per P*);
# * I = 1e-3, after a lead-in of 1 strain from I = 3.16e-3: the same factors (10 times the
#   cost of I = 0.01 for the same strain).
STEP_SCAN = OMP_NUM_THREADS=1 $(YADE_ENV) python3 -m yade_scripts.cli.step_scan
STEP_SCAN_STRAIN ?= 36
step-scan: step-scan-P1-I0.562 step-scan-Pinf-I0.562 step-scan-P1-I0.01 step-scan-Pinf-I0.01  ## the time step against the study's targets (after quasistatic-local)
step-scan-%-I0.562:
	$(STEP_SCAN) results/quasistatic-local/qs-$*-I0.1 results/step-scan/$*-I0.562 --I 0.562 --lead-in 2 --strain 40 \
		--factors 0.05,0.1,0.1,0.1 --impact 0.0075,0.015,0.03,0
step-scan-%-I0.01:
	$(STEP_SCAN) results/quasistatic-local/qs-$*-I0.01 results/step-scan/$*-I0.01 --strain $(STEP_SCAN_STRAIN)
# The collision limit's fraction at I = 0.1 and 0.01 (issue 32; make stability-impact has
# its energy balance): each from the chain's state at that I (STEP_SCAN_FROM: any folder of
# qs-<P*>-I<I> chains with checkpoints), paired against the halved rule (0.05, 0.0075),
# STEP_SCAN_STRAIN strains each; about 0.5 CPU hours per P* at I = 0.1 and 3 at 0.01.
STEP_SCAN_FROM ?= results/quasistatic-local
step-scan-impact: step-scan-impact-P1-I0.1 step-scan-impact-Pinf-I0.1 step-scan-impact-P1-I0.01 step-scan-impact-Pinf-I0.01  ## paired differences of impact_fraction 0.015, 0.03, 0.06 at I = 0.1 and 0.01
step-scan-impact-%:
	$(STEP_SCAN) $(STEP_SCAN_FROM)/qs-$* results/step-scan-impact/$* --strain $(STEP_SCAN_STRAIN) \
		--factors 0.05,0.1,0.1,0.1 --impact 0.0075,0.015,0.03,0.06
step-scan-%-I0.001:
	$(STEP_SCAN) results/quasistatic-local/qs-$*-I0.00316 results/step-scan/$*-I0.001 --I 0.001 --strain $(STEP_SCAN_STRAIN) --lead-in 1

# The report is written even when some runs failed (the sweep's exit status; they are listed).
study:  ## [TABLE=... OUT=... SWEEP_ARGS=...]: the study's grid or any table, then its report
	-$(YADE_ENV) python3 -m yade_scripts.sweep $(STUDY_TABLE) --out $(STUDY_OUT) $(STUDY_CONTINUATION) $(SWEEP_ARGS)
	$(YADE_ENV) python3 -m analysis study $(STUDY_OUT) $(STUDY_UNITS)

# Systematic error against cost: mu*, Phi, z_c against the time-step factor, N and the damping
# ratio at P* = 1 and dry, I = 0.1 and 0.01 (44 runs, N up to 8000: a cluster's job, e.g.
# SWEEP_ARGS="--cluster slurm --jobs 44"); QUICK=1: the 16 runs at I = 0.1, N <= 1000 (0.26 CPU
# hours: about 10 minutes on two idle cores; 41 minutes here with one worker beside other runs). Resumable (the sweep); report in OUT/report/report.md.
ACCURACY_TABLE = yade_scripts/tables/accuracy$(if $(QUICK),_quick).table
ACCURACY_OUT = results/accuracy$(if $(QUICK),-quick)
accuracy:  ## [QUICK=1]: mu*, Phi, z_c against time step, N and damping, and their cost
	-$(YADE_ENV) python3 -m yade_scripts.sweep $(ACCURACY_TABLE) --out $(ACCURACY_OUT) $(SWEEP_ARGS)
	$(YADE_ENV) python3 -m analysis accuracy $(ACCURACY_OUT)

# The stiff and extreme matrix (kappa 8400 ... 1e5, P* 0.1 and inf, V 1e-6 and 1e-2, I 1e-4 and
# 0.562; 18 short runs of N = 256 with energy tracking) and a verdict per case, resumable:
# results/stability/report.md.
stability:  ## 18 stiff and extreme short runs with their energy balance
	$(YADE_ENV) python3 -m yade_scripts.bench.stability
stability-impact:  ## the energy balance at impact_fraction 0.015, 0.03, 0.06, I = 0.1 and 0.01
	OMP_NUM_THREADS=1 $(YADE_ENV) python3 -m yade_scripts.bench.stability --impact

# The sweep on a real SLURM (tests/test_slurm.py, part of make test): a single-node cluster on
# loopback inside the root, Debian's SLURM installed into it on first use. slurm-up leaves
# one running for a demonstration sweep (it prints the command line); slurm-down ends it.
# The rootless routes' tools: the root built and entered by a user (tests/test_rootless.py
# runs it inside the root, as a user made for the test) and Charliecloud for the image
# (tests/test_image.py).
ROOTLESS_PACKAGES = debootstrap,fakeroot,charliecloud-runtime
SLURM_PACKAGES = slurmctld,slurmd,slurm-client,slurm-wlm-basic-plugins,slurm-wlm-torque,munge,iproute2
test-slurm:  ## the sweep on a single-node SLURM on loopback inside the root
	$(YADE_ENV) --with $(SLURM_PACKAGES) python3 -m pytest -q tests/test_slurm.py $(PYTEST_ARGS)
slurm-up:  ## that SLURM left up for a demonstration sweep
	$(YADE_ENV) --with $(SLURM_PACKAGES) python3 -m yade_scripts.testing.slurm up
slurm-down:  ## the SLURM of slurm-up ended
	$(YADE_ENV) --with $(SLURM_PACKAGES) python3 -m yade_scripts.testing.slurm down
tls-check:  ## whether a dying Dask worker breaks the other connections, TCP and TLS
	$(YADE_ENV) python3 -m yade_scripts.testing.tls_check

# YADE built from source (README, "Your own YADE"): its build dependencies, installed into the
# root on first use, for the fewest features (capillary_law/yade-from-source says which).
YADE_BUILD_PACKAGES = g++,make,cmake,libeigen3-dev,python3-dev,zlib1g-dev,libbz2-dev,libsqlite3-dev,libboost-python-dev,libboost-thread-dev,libboost-filesystem-dev,libboost-iostreams-dev,libboost-regex-dev,libboost-serialization-dev,libboost-system-dev,libboost-date-time-dev,libboost-log-dev,python3-mpmath,python3-ipython,python3-numpy,python3-matplotlib,python3-pygraphviz,python3-xlib,python3-sphinx,python3-tk
own-yade-source:  ## YADE built from the root's sources under a prefix (results/yade-source; about 48 min on 2 cores here), then a copy of the package builds its plugin against it and shears N = 64
	$(YADE_ENV) --with $(YADE_BUILD_PACKAGES) capillary_law/yade-from-source /opt/yade-src $(CURDIR)/results/yade-source

IMAGE ?= results/image/wetgran.tar.gz
image:  ## the YADE root with this package as a container image (IMAGE=...; docs/sweeps-and-clusters.md)
	mkdir -p $(dir $(IMAGE))
	$(YADE_ENV) capillary_law/make-image $(IMAGE)

setup:  ## set the environment up only
	$(YADE_ENV) --setup

clean:  ## remove the build
	rm -rf capillary_law/build
