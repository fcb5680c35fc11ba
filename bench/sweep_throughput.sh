#!/bin/bash
# Sweep throughput (points per second) against the single-worker rate times the number of
# workers: --jobs 1, --jobs 2 and mpirun -n 2 (one worker per rank; rank 0 also
# coordinates) on one sweep, each REPEAT times (best kept), then the parallel efficiency
#   efficiency(N) = rate(N workers) / (N x rate(1 worker)),
# and the CPU time of a point (the worker thread's, best of REPEAT) next to the serial one:
# where it stays the same, running N at once costs nothing extra, and a lower efficiency
# is cores taken by other processes, not the runner. Each round's line gives the share of
# the machine's CPU time that other processes used during each run.
# Also checks that the three result folders are byte-identical (timing.json aside).
#
#   bench/sweep_throughput.sh BUILD_DIR [SWEEP_FILE] [REPEAT]
# (default sweep: bench/sweep_bench.json, 24 equal points; REPEAT 3). The machine should be
# otherwise idle: other processes on the cores lower the parallel rates, not the serial one.
set -euo pipefail
build=${1:?build folder}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
file=${2:-$here/sweep_bench.json}
repeat=${3:-3}
sweep=$build/scenarios/sweep/sweep
sweep_mpi=$build/scenarios/sweep/sweep_mpi
work=$(mktemp -d /tmp/fbsim_sweep_bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# run_measured OUT_DIR CMD...: runs CMD and writes OUT_DIR.other: the share of the
# machine's CPU time (all cores) used by other processes while CMD ran, in percent (the
# busy time in /proc/stat minus CMD's own user + system time).
run_measured() {
  local out=$1
  shift
  /usr/bin/python3 - "$out" "$@" <<'PY'
import os, resource, subprocess, sys
def busy():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return sum(v) - v[3] - v[4], sum(v)  # busy (all but idle, iowait), total, in ticks
b0, t0 = busy()
r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
subprocess.run(sys.argv[2:], check=True, stdout=subprocess.DEVNULL)
r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
b1, t1 = busy()
hz = os.sysconf("SC_CLK_TCK")
own = (r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime) * hz
other = max(0.0, (b1 - b0) - own) / max(1, t1 - t0) * 100.0
with open(sys.argv[1] + ".other", "w") as f:
    f.write(f"{other:.1f}\n")
PY
}
other() { cat "$1.other"; }
rate() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['points_per_second'])" "$1/timing.json"; }
cpu() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['mean_point_cpu_seconds'])" "$1/timing.json"; }
min() { /usr/bin/python3 -c "import sys; print(min(float(x) for x in sys.argv[1:]))" "$@"; }
max() { /usr/bin/python3 -c "import sys; print(max(float(x) for x in sys.argv[1:]))" "$@"; }
have_mpi=0
if command -v mpirun > /dev/null && [ -x "$sweep_mpi" ]; then have_mpi=1; fi
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
r1=0 r2=0 rm=0 c1=1e9 c2=1e9 cm=1e9
# Interleaved (1, 2, MPI, 1, 2, MPI, ...), the best of each kept: a burst of load from
# elsewhere then hurts one repetition, not one configuration.
for i in $(seq 1 "$repeat"); do
  run_measured "$work/j1_$i" "$sweep" "$file" --jobs 1 --quiet --out "$work/j1_$i"
  r1=$(max "$r1" "$(rate "$work/j1_$i")")
  c1=$(min "$c1" "$(cpu "$work/j1_$i")")
  run_measured "$work/j2_$i" "$sweep" "$file" --jobs 2 --quiet --out "$work/j2_$i"
  r2=$(max "$r2" "$(rate "$work/j2_$i")")
  c2=$(min "$c2" "$(cpu "$work/j2_$i")")
  diff -r -x timing.json "$work/j1_1" "$work/j2_$i" > /dev/null || { echo "results of --jobs 1 and 2 differ" >&2; exit 1; }
  if [ $have_mpi = 1 ]; then
    run_measured "$work/mpi2_$i" mpirun --oversubscribe -n 2 "$sweep_mpi" "$file" --jobs 1 --quiet --out "$work/mpi2_$i"
    rm=$(max "$rm" "$(rate "$work/mpi2_$i")")
    cm=$(min "$cm" "$(cpu "$work/mpi2_$i")")
    diff -r -x timing.json "$work/j1_1" "$work/mpi2_$i" > /dev/null || { echo "results of mpirun -n 2 differ" >&2; exit 1; }
  fi
  line=$(printf "round %d: --jobs 1 %.2f points/s (others %s %%), --jobs 2 %.2f (others %s %%)" "$i" \
    "$(rate "$work/j1_$i")" "$(other "$work/j1_$i")" "$(rate "$work/j2_$i")" "$(other "$work/j2_$i")")
  [ $have_mpi = 1 ] && line=$(printf "%s, mpirun -n 2 %.2f (others %s %%)" "$line" "$(rate "$work/mpi2_$i")" "$(other "$work/mpi2_$i")")
  echo "$line"
done
echo "(others: the share of the machine's CPU time other processes used during that run; the"
echo " figures below are meaningful where it stays near 0)"
[ $have_mpi = 1 ] || rm=""
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$r1" "$r2" "$rm" "$(nproc)" "$file" "$c1" "$c2" "$cm" <<'PY'
import sys
r1, r2 = float(sys.argv[1]), float(sys.argv[2])
rm = float(sys.argv[3]) if sys.argv[3] else None
c1, c2, cm = float(sys.argv[6]), float(sys.argv[7]), float(sys.argv[8])
print(f"sweep throughput, {sys.argv[5]} ({sys.argv[4]} cores):")
print(f"  1 worker  (--jobs 1):        {r1:8.3f} points/s                     CPU per point {c1:.4f} s")
print(f"  2 workers (--jobs 2):        {r2:8.3f} points/s   efficiency {r2 / (2 * r1):6.1%}   CPU per point {c2:.4f} s ({c1 / c2:6.1%})")
if rm is not None:
    print(f"  2 ranks   (mpirun -n 2):     {rm:8.3f} points/s   efficiency {rm / (2 * r1):6.1%}   CPU per point {cm:.4f} s ({c1 / cm:6.1%})")
else:
    print("  mpirun -n 2: skipped (mpirun or sweep_mpi missing)")
print("  results byte-identical across the runs (timing.json aside)")
PY
