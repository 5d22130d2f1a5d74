"""Benchmark rounds: medians, per-round ratios and verdicts on hand-made rows."""
import pytest

from yade_scripts.bench import rounds as bench_rounds

ROWS = [dict(case=c, threads=n, round=k, steps_per_s=rate)
        for k, scale in enumerate((1.0, 0.5, 0.8))  # the machine drifts between rounds
        for c, one, two in (("x", 100.0, 180.0), ("y", 100.0, 150.0))
        for n, rate in ((1, one * scale), (2, two * scale))]


def test_ratios_are_taken_within_each_round_so_drift_cancels():
    assert bench_rounds.ratios(ROWS, "case", dict(case="x", threads=2), dict(case="x", threads=1)) == pytest.approx([1.8] * 3)
    median, spread = bench_rounds.summarise(ROWS, "case")[("x", 1)]
    assert median == pytest.approx(80.0) and spread == pytest.approx(0.5 / 0.8)


def test_verdicts_and_speedup_lines():
    assert bench_rounds.verdict([1.8, 1.9], 1.7).endswith(": met")
    assert bench_rounds.verdict([1.5, 1.6], 1.7).endswith(": NOT met")
    assert bench_rounds.verdict([1.5, 1.8], 1.7).endswith(": undecided (spread)")
    lines = bench_rounds.speedup_lines(ROWS, "case")
    assert lines == ["- 2-thread speed-up, x: 1.80 (rounds 1.80-1.80; goal >= 1.7): met",
                     "- 2-thread speed-up, y: 1.50 (rounds 1.50-1.50; goal >= 1.7): NOT met"]


def test_bench_shear_reports_the_core_to_core_latency_or_why_not(tmp_path, monkeypatch):
    from yade_scripts.bench import shear
    tool = tmp_path / "core_latency"
    monkeypatch.setattr(shear, "LATENCY", str(tool))
    monkeypatch.setattr(shear.os, "cpu_count", lambda: 2)
    assert shear.core_latency_line() == []  # no tool built: no line
    tool.write_text("#!/bin/sh\necho 281.6\n")
    tool.chmod(0o755)
    assert shear.core_latency_line()[0].startswith("- core-to-core latency, CPUs 0 and 1: 282 ns one way")
    tool.write_text("#!/bin/sh\necho 'core_latency: cannot run on CPUs 0 and 1' >&2\nexit 2\n")
    assert shear.core_latency_line() == ["- core-to-core latency: not measured (core_latency: cannot run on CPUs 0 and 1)"]
    monkeypatch.setattr(shear.os, "cpu_count", lambda: 1)
    assert shear.core_latency_line() == []  # one CPU: nothing to measure
