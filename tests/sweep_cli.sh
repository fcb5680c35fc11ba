#!/bin/bash
# Command-line tests of the sweep runner (docs/sweeps.md; registered in
# scenarios/sweep/tests.cmake), against the real binaries.
#
#   sweep_cli.sh CASE WORK_DIR SWEEP SWEEP_MPI_OR_EMPTY DATA_DIR
#
# Each CASE works in a fresh WORK_DIR/CASE and exits 0 when every check holds, 1 with
# "FAIL: ..." otherwise, 77 (ctest: skipped) when what it needs is missing (mpirun).
set -u
set -m  # job control: a background run gets SIGINT

case_name=$1
work=$2/$1
SWEEP=$3
SWEEP_MPI=$4
DATA=$5

rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1

background_pid=
cleanup() { [ -n "$background_pid" ] && kill -KILL "$background_pid" 2>/dev/null; }
trap cleanup EXIT

fail() {
  echo "FAIL [$case_name]: $*" >&2
  exit 1
}
run() {
  out=$("$@" 2>&1)
  rc=$?
}
same_tree() {  # same_tree A B: every file but timing.json byte-identical, hidden ones included
  diff -r -x timing.json "$1" "$2" > diff.txt 2>&1 || fail "$1 and $2 differ: $(head -20 diff.txt)"
  [ -f "$1/results.csv" ] || fail "$1/results.csv missing"
}

mpi_run() {  # mpi_run N ARGS...: sweep_mpi on N ranks (root allowed, oversubscribed)
  local n=$1
  shift
  # (LeakSanitizer off under MPI in a sanitizer build: OpenMPI's own allocations at exit.)
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
    mpirun --oversubscribe -n "$n" "$SWEEP_MPI" "$@"
}

wait_for_points() {  # wait_for_points JOURNAL TRIES: until JOURNAL holds two finished points (TRIES x 20 ms at most)
  for _ in $(seq 1 "$2"); do
    [ -f "$1/points.jsonl" ] && [ "$(wc -l < "$1/points.jsonl")" -ge 2 ] && return
    sleep 0.02
  done
}

reap_background() {  # waits for $background_pid; its exit status in rc
  wait $background_pid
  rc=$?
  background_pid=
}

case "$case_name" in
  threads)
    # --jobs 1, 2 and 3: byte-identical outputs (per-point summaries included).
    for j in 1 2 3; do
      run "$SWEEP" "$DATA/tiny_arm2.json" --jobs $j --summaries --out j$j
      [ $rc -eq 0 ] || fail "--jobs $j exited $rc: $out"
    done
    same_tree j1 j2
    same_tree j1 j3
    [ "$(wc -l < j1/results.csv)" -eq 7 ] || fail "expected 6 rows: $(cat j1/results.csv)"
    [ -f j1/points/5/X02/summary.json ] || fail "no per-point summary: $(find j1)"
    grep -q '"workers": 2' j2/timing.json || fail "timing.json of --jobs 2: $(cat j2/timing.json)"
    [ ! -e .j1.fbsim-sweep-journal ] || fail "the journal was not removed after the commit"
    # A Stewart sweep with stopped runs (Table 1's gains) and an arm3 Latin hypercube.
    for f in tiny_mixed lhs_arm3; do
      run "$SWEEP" "$DATA/$f.json" --jobs 1 --out ${f}_1
      [ $rc -eq 0 ] || fail "$f --jobs 1 exited $rc: $out"
      run "$SWEEP" "$DATA/$f.json" --jobs 2 --out ${f}_2
      [ $rc -eq 0 ] || fail "$f --jobs 2 exited $rc: $out"
      same_tree ${f}_1 ${f}_2
    done
    grep -q '^1,1,stopped,' tiny_mixed_1/results.csv || fail "Table 1's gains did not stop: $(cat tiny_mixed_1/results.csv)"
    grep -q '^0,0.1,completed,' tiny_mixed_1/results.csv || fail "the scaled gains did not complete: $(cat tiny_mixed_1/results.csv)"
    ;;
  mpi)
    if ! command -v mpirun > /dev/null; then
      echo "SKIPPED: mpirun not found (Debian: apt-get install openmpi-bin libopenmpi-dev; scripts/packages.txt lists them)"
      exit 77
    fi
    if [ -z "$SWEEP_MPI" ] || [ ! -x "$SWEEP_MPI" ]; then
      echo "SKIPPED: sweep_mpi was not built (CMake did not find MPI: install libopenmpi-dev and re-run cmake)"
      exit 77
    fi
    run "$SWEEP" "$DATA/tiny_arm2.json" --jobs 1 --summaries --out ref
    [ $rc -eq 0 ] || fail "reference run exited $rc: $out"
    for n in 2 3; do
      run mpi_run $n "$DATA/tiny_arm2.json" --summaries --out mpi$n
      [ $rc -eq 0 ] || fail "mpirun -n $n exited $rc: $out"
      same_tree ref mpi$n
      grep -q "\"ranks\": $n" mpi$n/timing.json || fail "timing.json of -n $n: $(cat mpi$n/timing.json)"
    done
    # Rank 0 as a pure coordinator (--jobs 0), and more worker ranks (3) than points (2).
    run mpi_run 4 "$DATA/tiny_mixed.json" --jobs 0 --out mixed_mpi
    [ $rc -eq 0 ] || fail "mpirun -n 4 --jobs 0 exited $rc: $out"
    run "$SWEEP" "$DATA/tiny_mixed.json" --jobs 1 --out mixed_ref
    same_tree mixed_ref mixed_mpi
    # interrupt_sweep WHAT: starts the slow sweep on 2 ranks into int/, waits for two
    # finished points, sends the signal (WHAT: "group": SIGINT to the job's process group,
    # the subshell and mpirun, which passes SIGTERM on; "rank1": SIGTERM to rank 1 alone),
    # waits; then checks rank 0 stopped cleanly: non-zero exit, its message, no --out, no
    # staging folder, the journal holds fewer than all points.
    journal=.int.fbsim-sweep-journal
    interrupt_sweep() {
      rm -rf int $journal
      mpi_run 2 "$DATA/slow_arm2_200s.json" --out int > bg.txt 2>&1 &
      background_pid=$!
      wait_for_points $journal 1000
      if [ "$1" = group ]; then
        kill -INT -- -$background_pid
      else
        local worker="" p
        for p in $(pgrep -f "sweep_mpi $DATA/slow_arm2_200s.json"); do
          tr '\0' '\n' < /proc/$p/environ 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1" && worker=$p
        done
        [ -n "$worker" ] || fail "rank 1's process not found"
        kill -TERM "$worker"
      fi
      reap_background
      [ $rc -ne 0 ] || fail "interrupted mpirun ($1) exited 0: $(cat bg.txt)"
      grep -q "interrupted by SIG" bg.txt || fail "rank 0 did not stop cleanly ($1): $(cat bg.txt)"
      [ ! -e int ] || fail "--out exists after the interruption ($1)"
      ls -a | grep -q "fbsim-staging" && fail "a staging folder was left ($1): $(ls -a)"
      done_before=$(wc -l < $journal/points.jsonl)
      [ "$done_before" -lt 24 ] || fail "the sweep finished before the interruption ($1)"
    }
    run "$SWEEP" "$DATA/slow_arm2_200s.json" --jobs 2 --out int_ref
    # SIGINT to mpirun (it sends SIGTERM to the ranks): rank 0 keeps the journal and removes
    # its staging folder, every rank ends; --resume on another number of ranks finishes it.
    interrupt_sweep group
    run mpi_run 3 "$DATA/slow_arm2_200s.json" --resume --out int
    [ $rc -eq 0 ] || fail "--resume under mpirun -n 3 exited $rc: $out"
    same_tree int_ref int
    grep -q "\"points_resumed\": $done_before" int/timing.json || fail "timing.json: $(cat int/timing.json)"
    # SIGTERM to one worker rank only: its point stops, rank 0 is told and stops the whole
    # sweep the same way, every rank ends.
    interrupt_sweep rank1
    grep -q "interrupted by SIGTERM" bg.txt || fail "rank 0 names another signal: $(cat bg.txt)"
    run mpi_run 2 "$DATA/slow_arm2_200s.json" --resume --out int
    [ $rc -eq 0 ] || fail "--resume after rank 1's interruption exited $rc: $out"
    same_tree int_ref int
    # A bad sweep file under MPI: refused by rank 0 before anything runs, every rank ends.
    run mpi_run 2 "$DATA/bad_key.json" --out mpi_bad
    [ $rc -ne 0 ] || fail "a bad sweep file was accepted under MPI"
    echo "$out" | grep -q "unknown key 'controller.no_such_gain'" || fail "message: $out"
    [ ! -e mpi_bad ] || fail "--out was created for a refused sweep"
    ;;
  resume)
    run "$SWEEP" "$DATA/slow_arm2.json" --jobs 1 --out ref
    [ $rc -eq 0 ] || fail "reference run exited $rc: $out"
    # Interrupt after two finished points.
    "$SWEEP" "$DATA/slow_arm2.json" --jobs 1 --out res > bg.txt 2>&1 &
    background_pid=$!
    journal=.res.fbsim-sweep-journal
    wait_for_points $journal 600
    kill -INT $background_pid
    reap_background
    [ $rc -eq 130 ] || fail "interrupted sweep exited $rc (expected 130): $(cat bg.txt)"
    grep -q "run the same command with --resume" bg.txt || fail "no resume hint: $(cat bg.txt)"
    [ ! -e res ] || fail "--out exists after the interruption"
    done_before=$(wc -l < $journal/points.jsonl)
    [ "$done_before" -ge 2 ] && [ "$done_before" -lt 12 ] || fail "journal has $done_before points"
    # Without --resume the journal is not thrown away.
    run "$SWEEP" "$DATA/slow_arm2.json" --jobs 1 --out res
    [ $rc -eq 1 ] || fail "a second run without --resume exited $rc: $out"
    echo "$out" | grep -q "Run again with --resume" || fail "message: $out"
    # A kill during a journal write leaves a torn last line: dropped on resume.
    printf '{"index": 7, "outcome": "comp' >> $journal/points.jsonl
    run "$SWEEP" "$DATA/slow_arm2.json" --jobs 2 --resume --out res
    [ $rc -eq 0 ] || fail "--resume exited $rc: $out"
    echo "$out" | grep -q "resuming: $done_before of 12 points are done.*a torn last line was dropped" || fail "resume message: $out"
    same_tree ref res
    grep -q "\"points_run_now\": $((12 - done_before))" res/timing.json || fail "timing.json: $(cat res/timing.json)"
    [ ! -e $journal ] || fail "journal left after the resumed sweep finished"
    # SIGKILL after a few points: the staging folder and the lock file stay; --resume
    # removes the stale staging folder, takes the lock over and finishes.
    "$SWEEP" "$DATA/slow_arm2.json" --jobs 2 --out killed > bg.txt 2>&1 &
    background_pid=$!
    wait_for_points .killed.fbsim-sweep-journal 600
    kill -KILL $background_pid
    reap_background
    ls -a | grep -q "^\.killed\.fbsim-staging-" || fail "no staging folder left by the killed run: $(ls -a)"
    run "$SWEEP" "$DATA/slow_arm2.json" --jobs 1 --resume --out killed
    [ $rc -eq 0 ] || fail "--resume after SIGKILL exited $rc: $out"
    echo "$out" | grep -q "left behind by an earlier run" || fail "stale staging not reported: $out"
    same_tree ref killed
    ls -a | grep -q "^\.killed\.fbsim-" && fail "left after the resumed sweep: $(ls -a)"
    # The journal of another sweep is refused.
    mkdir -p .other.fbsim-sweep-journal
    printf '{"fbsim_sweep_journal": 1, "written_by": "fbsim", "fingerprint": "0000000000000000"}\n' > .other.fbsim-sweep-journal/journal.json
    run "$SWEEP" "$DATA/slow_arm2.json" --resume --out other
    [ $rc -eq 1 ] || fail "another sweep's journal was accepted ($rc): $out"
    echo "$out" | grep -q "belongs to another sweep" || fail "message: $out"
    ;;
  refuse)
    run "$SWEEP" "$DATA/bad_key.json" --out bad
    [ $rc -eq 1 ] || fail "bad key: exit $rc: $out"
    echo "$out" | grep -q "bad_key.json: point 0 (controller.gamma = 4, controller.no_such_gain = 1): .*unknown key 'controller.no_such_gain'" ||
      fail "bad key message: $out"
    [ ! -e bad ] || fail "--out created for a refused sweep"
    run "$SWEEP" "$DATA/bad_value.json" --out bad
    [ $rc -eq 1 ] || fail "bad value: exit $rc: $out"
    echo "$out" | grep -q "point 1 (controller.gamma = 2): .*gamma^2 > max(k_d1, k_d2)" || fail "bad value message: $out"
    printf '{"scenario": "arm2_delay", "parameters": [{"key": "t_end", "from": 1, "to": 2}]}' > nocount.json
    run "$SWEEP" nocount.json --out bad
    [ $rc -eq 1 ] && echo "$out" | grep -q "'parameters\[0\]' has 'from' and 'to' but no 'count'" || fail "no count: $rc $out"
    printf '{"scenario": "arm2_delay", "parameters": [' > broken.json
    run "$SWEEP" broken.json --out bad
    [ $rc -eq 1 ] && echo "$out" | grep -q "broken.json" || fail "broken JSON: $rc $out"
    [ ! -e bad ] || fail "--out created for a refused sweep"
    # --out is checked as for every binary: a user's folder is refused, untouched.
    mkdir -p mine && echo x > mine/thesis.txt
    run "$SWEEP" "$DATA/tiny_arm2.json" --out mine
    [ $rc -eq 1 ] && echo "$out" | grep -q "did not write" || fail "user's folder: $rc $out"
    [ "$(cat mine/thesis.txt)" = x ] || fail "the user's file changed"
    run "$SWEEP" "$DATA/tiny_arm2.json" --check
    [ $rc -eq 0 ] && echo "$out" | grep -q "6 points of arm2_delay, every config valid" || fail "--check: $rc $out"
    run "$SWEEP" "$DATA/no_such_file.json"
    [ $rc -eq 2 ] || fail "missing file: exit $rc (expected 2): $out"
    ;;
  failing_point)
    run "$SWEEP" "$DATA/failing_arm2.json" --jobs 2 --out f
    [ $rc -eq 0 ] || fail "exit $rc: $out"
    grep -q '^0,10,5,20,10,10,5,completed,,' f/results.csv || fail "first point: $(cat f/results.csv)"
    grep -q "^1,60,30,1,1,60,30,failed,\"d: case 'd' diverged at t = " f/results.csv || fail "second point: $(cat f/results.csv)"
    echo "$out" | grep -q "1 completed, 0 stopped, 1 failed" || fail "report: $out"
    ;;
  plots)
    run "$SWEEP" "$DATA/tiny_arm2.json" --jobs 2 --plots --out p2
    [ $rc -eq 0 ] || fail "exit $rc: $out"
    [ -s p2/figures/settling_time_s.png ] || fail "no heat map: $(ls -R p2)"
    printf '{"scenario": "arm2_delay", "base": {"t_end": 0.3, "cases": [{"name": "c", "delay": 0.1, "x0": [1.2, 0.3, 0, 0]}]}, "parameters": [{"key": "cases[0].delay", "values": [0, 0.1, 0.2]}], "plot": ["c.l2_ratio", "c.max_abs_tau_Nm"]}' > one.json
    run "$SWEEP" one.json --plots --out p1
    [ $rc -eq 0 ] || fail "exit $rc: $out"
    [ -s p1/figures/l2_ratio.png ] && [ -s p1/figures/max_abs_tau_Nm.png ] || fail "no line plots: $(ls -R p1)"
    [ "$(ls p1/figures | wc -l)" -eq 2 ] || fail "expected the two figures of 'plot': $(ls p1/figures)"
    ;;
  *)
    fail "unknown case"
    ;;
esac
echo "PASS [$case_name]"
