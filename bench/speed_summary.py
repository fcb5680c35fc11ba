#!/usr/bin/python3
"""Issue 11's speed table, every row measured in one invocation (the machine is noisy:
figures compared with each other come from the same run, one after the other).

    /usr/bin/python3 bench/speed_summary.py [BUILD_DIR] [--rounds N]

BUILD_DIR defaults to build/ (a Release build with the benchmarks: scripts/setup.sh).
Prints a Markdown table: each row, its figure, the reference it is compared with, the
ratio, and the command that measures it alone. Rates are the best of N rounds (default 3)
of each benchmark, so a short burst of load from elsewhere does not decide a row. The
load average before and after is printed with the table: figures taken under load are
not comparable with figures taken idle.

Writes nothing but a temporary output folder of the Stewart scenario (under the system's
temporary directory, removed afterwards).
"""

import json
import os
import re
import subprocess
import sys
import tempfile


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out.stdout


def gbench(build, binary, pattern, min_time=0.5):
    """items_per_second of each benchmark whose name matches `pattern` (one run)."""
    out = run([os.path.join(build, "bench", binary), "--benchmark_filter=" + pattern,
               "--benchmark_format=json", "--benchmark_min_time=%g" % min_time])
    rates = {}
    for b in json.loads(out)["benchmarks"]:
        name = re.sub(r"/min_time:[0-9.]+", "", b["name"]).replace("/manual_time", "").replace("/real_time", "")
        if "items_per_second" in b:
            rates[name] = b["items_per_second"]
        else:  # frames: time per iteration
            unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
            rates[name] = 1.0 / (b["real_time"] * unit)
    return rates


def best(rounds, fn):
    """Per key, the largest value over `rounds` calls of fn()."""
    merged = {}
    for _ in range(rounds):
        for k, v in fn().items():
            merged[k] = max(v, merged.get(k, 0.0))
    return merged


def mujoco(build, steps=2000):
    out = run([os.path.join(build, "bench", "bench_mujoco_stewart"), str(steps)])
    rates = {}
    for line in out.splitlines():
        m = re.match(r"\s*(.+?)\s{2,}(\d+) steps/s", line)
        if m:
            rates[m.group(1).strip()] = float(m.group(2))
    return rates


def stewart_scenario(build):
    with tempfile.TemporaryDirectory(prefix="fbsim_speed_summary_") as tmp:
        out = os.path.join(tmp, "stewart")
        run([os.path.join(build, "scenarios", "stewart", "stewart"), "--quiet", "--out", out])
        with open(os.path.join(out, "timing.json")) as f:
            timing = json.load(f)
    return {k: v["steps_per_second"] for k, v in timing.items() if isinstance(v, dict) and "steps_per_second" in v}


def main():
    args = [a for a in sys.argv[1:]]
    rounds = 3
    if "--rounds" in args:
        i = args.index("--rounds")
        rounds = int(args[i + 1])
        del args[i:i + 2]
    build = args[0] if args else "build"
    if not os.path.isdir(os.path.join(build, "bench")):
        sys.exit("speed_summary: %s/bench not found (build with scripts/setup.sh first)" % build)
    load_before = os.getloadavg()[0]

    mj = best(rounds, lambda: mujoco(build))
    st = best(rounds, lambda: gbench(build, "bench_stewart", r"BM_StewartScenarioStep/2/1/8/1/[12]$|BM_StewartScenarioStepOnly/2/1/8/1/1$|BM_StewartScenarioStepExplicitRows/0/5/8/1/1$"))
    sc = best(rounds, lambda: stewart_scenario(build))
    a2 = best(rounds, lambda: gbench(build, "bench_arm2", "BM_Arm2Scenario/|BM_Arm2BareBulletStep"))
    a3 = best(rounds, lambda: gbench(build, "bench_arm3", "BM_Arm3Scenario|BM_Arm3BareBulletStep"))
    rd = best(rounds, lambda: gbench(build, "bench_renderer", "BM_Render640x480/|BM_RenderAndWritePng640x480|BM_RecordFrames640x480", 1.0))
    load_after = os.getloadavg()[0]

    def k(v):
        return "%.1f k" % (v / 1e3)

    def mj_row(prefix):
        return next((v for n, v in mj.items() if n.startswith(prefix)), None)
    mj_rate = mj_row("MuJoCo")
    bullet_default = mj_row("Bullet direct + projection")  # the scenario's default since the seventh pass
    bullet_si = mj_row("Bullet SI, explicit rows")  # the default from the fourth to the seventh pass
    bullet_rows = mj_row("Bullet SI + projection, explicit")  # Bullet's own rows
    bullet_open = mj_row("Bullet step, loops open")
    bench_scen = st["BM_StewartScenarioStep/2/1/8/1/2"]
    bench_issue = st["BM_StewartScenarioStep/2/1/8/1/1"]
    bench_only = st["BM_StewartScenarioStepOnly/2/1/8/1/1"]
    bench_si = st["BM_StewartScenarioStepExplicitRows/0/5/8/1/1"]
    a2_loop, a2_bare = a2["BM_Arm2Scenario"], a2["BM_Arm2BareBulletStep"]
    a3_bare = a3["BM_Arm3BareBulletStep"]

    rows = [
        ("Stewart: Bullet (direct solve + projection: the default) vs MuJoCo 2.2, same model (`bench_mujoco_stewart 2000`)",
         k(bullet_default), "MuJoCo " + k(mj_rate), "%.3f" % (bullet_default / mj_rate), ">= 1"),
        ("Stewart: Bullet SI (5 it.) on the explicit rows + projection vs MuJoCo (same run)",
         k(bullet_si), "MuJoCo " + k(mj_rate), "%.3f" % (bullet_si / mj_rate), ">= 1"),
        ("Stewart: Bullet SI with Bullet's own rows + projection vs MuJoCo (same run)",
         k(bullet_rows), "MuJoCo " + k(mj_rate), "%.3f" % (bullet_rows / mj_rate), ">= 1"),
    ]
    if bullet_open:
        rows.append(("Stewart: Bullet's step with the loops open (the floor, same run)", k(bullet_open),
                     "MuJoCo " + k(mj_rate), "%.3f" % (bullet_open / mj_rate), "(reference)"))
    rows += [
        ("Stewart: step + TCAC + projection, the default solver (`bench_stewart BM_StewartScenarioStep/2/1/8/1/1`)",
         k(bench_issue), "MuJoCo " + k(mj_rate), "%.3f" % (bench_issue / mj_rate), ">= 1 (87 k)"),
        ("Stewart: the same, the world's construction not timed (`BM_StewartScenarioStepOnly/2/1/8/1/1`)",
         k(bench_only), "MuJoCo " + k(mj_rate), "%.3f" % (bench_only / mj_rate), ">= 1 (87 k)"),
        ("Stewart: the same with SI on the explicit rows (`BM_StewartScenarioStepExplicitRows/0/5/8/1/1`)",
         k(bench_si), "MuJoCo " + k(mj_rate), "%.3f" % (bench_si / mj_rate), ">= 1 (87 k)"),
        ("Stewart: the scenario as run, scaled/tcac (`stewart --out DIR`, timing.json)",
         k(sc["scaled/tcac"]), "bench `Step/2/1/8/1/2` " + k(bench_scen),
         "%.3f" % (sc["scaled/tcac"] / bench_scen), ">= 0.9"),
        ("2-link arm: scenario loop (`bench_arm2 BM_Arm2Scenario`)", k(a2_loop), "bare step " + k(a2_bare),
         "%.3f" % (a2_loop / a2_bare), ">= 520 k; >= 0.9 of the bare step"),
    ]
    for name in ("nnac_cuc", "nnac", "ac"):
        v = a3["BM_Arm3Scenario/" + name]
        rows.append(("3-link arm: scenario loop, %s (`bench_arm3 BM_Arm3Scenario/%s`)" % (name, name), k(v),
                     "bare step " + k(a3_bare), "%.3f" % (v / a3_bare), "(no target)"))
    rows += [
        ("Renderer 640x480, Stewart scene (`bench_renderer BM_Render640x480`)", "%.0f frames/s" % rd["BM_Render640x480"],
         "", "", ">= 300 frames/s"),
        ("Render + PNG on one thread (`BM_RenderAndWritePng640x480`)", "%.0f frames/s" % rd["BM_RenderAndWritePng640x480"],
         "", "", ">= 150 frames/s"),
        ("Render + PNG, encoding on its thread (`BM_RecordFrames640x480`)",
         "%.0f frames/s" % rd["BM_RecordFrames640x480"], "", "", ">= 150 frames/s"),
    ]
    print("load average (1 min): %.2f before, %.2f after; best of %d rounds" % (load_before, load_after, rounds))
    print()
    print("| what | rate | reference (same run) | ratio | target |")
    print("|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main()
