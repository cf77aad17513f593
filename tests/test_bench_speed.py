"""``drake-nav bench speed``: the summary of its rows (no simulation here; the rows
themselves are simulate's summary fields)."""

from drake_nav.bench.speed import summarize


def _row(site, method, profile, plant, ratio, outcome="reached", violations=0):
    return {"site": site, "method": method, "profile": profile, "plant": plant,
            "outcome": outcome, "time_s": 10 * ratio, "t_bound_s": 10.0,
            "time_ratio": ratio, "collisions": 0, "violations": violations,
            "update_ms_median": 0.4, "cpu_time_s": ratio / 2}


def test_summary_pairs_nmpc_on_the_sites_both_reached():
    rows = [_row("construction_site", "veshp+erg", "fast", "kinematic", 1.2),
            _row("montecarlo:0", "veshp+erg", "fast", "kinematic", 1.3),
            _row("montecarlo:1", "veshp+erg", "fast", "kinematic", 2.0, violations=1),
            _row("montecarlo:0", "veshp+nmpc", None, "kinematic", 1.0),
            _row("montecarlo:1", "veshp+nmpc", None, "kinematic", 9.0, outcome="timeout")]
    erg, nmpc = summarize(rows)
    assert erg["construction_site_time_ratio"] == 1.2
    assert erg["construction_site_realtime_factor"] == 20.0  # 12 s simulated in 0.6 s
    assert nmpc["construction_site_realtime_factor"] is None  # not run there
    assert erg["montecarlo_median_time_ratio"] == 1.65
    assert erg["paired_sites"] == 1 and erg["vs_nmpc"] == 1.3
    assert erg["violations"] == 1 and nmpc["not_reached"] == 1


def test_vs_nmpc_time_compares_mission_times_where_the_bounds_differ():
    # NMPC drives a shorter path (a lower bound): its ratio is the ERG's, its time less.
    rows = [_row("montecarlo:0", "veshp+erg", "fast", "kinematic", 1.2),
            _row("montecarlo:1", "veshp+erg", "fast", "kinematic", 1.2),
            _row("montecarlo:0", "veshp+nmpc", None, "kinematic", 1.2),
            _row("montecarlo:1", "veshp+nmpc", None, "kinematic", 1.2)]
    for row in rows[2:]:
        row["time_s"], row["t_bound_s"] = 8.0, 8.0 / 1.2
    erg, nmpc = summarize(rows)
    assert erg["vs_nmpc"] == 1.0 and erg["vs_nmpc_time"] == 1.5
    assert nmpc["vs_nmpc_time"] == 1.0


def test_perception_reaches_the_simulation(monkeypatch):
    import drake_nav.simulation as simulation
    from drake_nav.bench.speed import run_one

    seen = {}
    real = simulation.simulate

    def spy(scenario, method, **keywords):
        seen.update(keywords)
        return real(scenario, method, **keywords)

    monkeypatch.setattr(simulation, "simulate", spy)
    row = run_one(3, "veshp+erg", "fast", "kinematic", time_limit=1.0, perception="lidar")
    assert seen["perception"] == "lidar" and row["perception"] == "lidar"
    assert row["outcome"] == "timeout" and row["violations"] == 0
