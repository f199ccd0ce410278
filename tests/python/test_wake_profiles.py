"""scripts/wake_profiles.py on synthetic run folders: it reads h and the filter settings from
case.toml, the reversed length from summary.json and the strongest reversed velocity from
wake_axis.csv, writes a plot, and refuses a folder without the files or a wrong label count."""
import json
import os
import subprocess
import sys

SCRIPT = os.path.join(os.environ.get("FLAPFSI_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                      "scripts", "wake_profiles.py")


def make_run(folder, cells, length, local_step):
    os.makedirs(folder)
    with open(os.path.join(folder, "case.toml"), "w") as f:
        f.write("[flow]\ndim = 3\nx_min = -4.0\nx_max = 8.0\ny_min = -4.0\ny_max = 4.0\n"
                f"z_min = -4.0\nz_max = 4.0\ncells = {cells}\ngfd_filter = 0.01\n"
                f"gfd_filter_local_step = {'true' if local_step else 'false'}\n[flow_body]\nradius = 0.5\n")
    with open(os.path.join(folder, "wake_axis.csv"), "w") as f:
        f.write("coord,value\n")
        for k in range(301):  # u = x (x - L) / L²: reversed on (0, L), least −1/4 at L/2
            x = 0.01 * k
            f.write(f"{x},{x * (x - length) / length ** 2}\n")
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump({"recirculation_length": length}, f)


def run(*args, check=True):
    return subprocess.run([sys.executable, SCRIPT, *args], check=check, capture_output=True, text=True)


def test_reads_runs_and_plots(tmp_path):
    a, b = str(tmp_path / "a"), str(tmp_path / "b")
    make_run(a, 32, 0.6, False)
    make_run(b, 48, 0.8, True)
    out = tmp_path / "wake.png"
    res = json.loads(run(a, b, "--reference", "0.9", "--out", str(out)).stdout)
    assert [r["h_over_D"] for r in res] == [0.25, 8.0 / 48]
    assert [r["recirculation_length"] for r in res] == [0.6, 0.8]
    assert [r["gfd_filter_local_step"] for r in res] == [False, True]
    assert abs(res[0]["min_u"] + 0.25) < 1e-3 and abs(res[1]["min_u"] + 0.25) < 1e-3
    assert res[1]["label"] == "h = D/6, filter 0.01 per node step"
    assert out.stat().st_size > 1000


def test_bad_input(tmp_path):
    a = str(tmp_path / "a")
    make_run(a, 32, 0.6, False)
    os.remove(os.path.join(a, "wake_axis.csv"))
    r = run(a, check=False)
    assert r.returncode != 0 and "has no wake_axis.csv" in r.stderr
    b = str(tmp_path / "b")
    make_run(b, 32, 0.6, False)
    r = run(b, "--label", "x", "--label", "y", check=False)
    assert r.returncode != 0 and "2 --label given for 1 runs" in r.stderr
    # a case.toml without the lattice's cell count (the shared reader of scripts/flowrun.py)
    c = str(tmp_path / "c")
    make_run(c, 32, 0.6, False)
    case = os.path.join(c, "case.toml")
    with open(case) as f:
        text = f.read().replace("cells = 32\n", "")
    with open(case, "w") as f:
        f.write(text)
    r = run(c, check=False)
    assert r.returncode != 0 and "has no flow.cells" in r.stderr
