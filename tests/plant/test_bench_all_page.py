"""`auv-hil bench all --markdown FILE`: the page names the date, the machine and each command beside the figures
it measured, and a benchmark that failed is written down as failed."""
from hil_sim.bench import all as bench_all
from hil_sim.bench import plant as bench_plant
from plant_helpers import nps


def test_the_page_carries_date_machine_command_and_the_measured_figures():
    result = bench_plant.measure(nps(), steps=300)
    runs = [{"name": "plant", "command": "auv-hil bench plant --steps 300 --json", "status": 0, "wall_s": 0.5,
             "result": result},
            {"name": "hil", "command": "auv-hil bench hil --json", "status": 2, "wall_s": 0.1,
             "error": "exit status 2: auv-hil bench hil: error: no free port"}]
    host = bench_all.machine()
    page = bench_all.markdown(runs, host, "2026-12-18 14:00 UTC", "auv-hil bench all --markdown docs/benchmarks.md")
    assert "Generated on 2026-12-18 14:00 UTC by `auv-hil bench all --markdown docs/benchmarks.md`" in page
    assert "2026-12-18 14:00 UTC" in page and host["cpu"] in page and f"({host['cpus']} logical CPUs)" in page
    assert "`auv-hil bench plant --steps 300 --json` (0.5 s)" in page
    assert f"| RK4 steps per second (batch) | {result['steps_per_s']:,.0f} |" in page
    assert "## hil" in page and "FAILED: exit status 2: auv-hil bench hil: error: no free port" in page
