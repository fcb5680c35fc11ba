#!/bin/bash
# Command-line tests of --out, the lock, interruptions and exit codes, against the real
# binaries (docs/reliability.md, "Outputs"; registered in scenarios/common/CMakeLists.txt).
#
#   cli_outputs.sh CASE WORK_DIR STEWART ARM2_DELAY ARM3_COUPLED STEWART_JACOBIAN
#
# Each CASE works in a fresh WORK_DIR/CASE and exits 0 when every check holds, else 1
# with "FAIL: ..." and the binary's output.
set -u
set -m  # job control: background runs get SIGINT (a shell without it ignores SIGINT for them)

case_name=$1
work=$2/$1
STEWART=$3
ARM2=$4
ARM3=$5
JACOBIAN=$6

rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1

# Short runs of each scenario (a fraction of a second to a few seconds).
stewart_fast=("$STEWART" --t-end 0.02 --gain-set scaled --run tcac --quiet)
arm2_fast=("$ARM2" --t-end 0.05 --case h0.5_X01)
arm3_fast=("$ARM3" --t-end 0.3 --set evaluation.t_start=0.1 --controller ac --quiet)
# A run long enough to be interrupted (300 s simulated, about 40 s of wall time).
stewart_long=("$STEWART" --t-end 300 --gain-set scaled --run tcac --quiet)

background_pid=
cleanup() { [ -n "$background_pid" ] && kill -KILL "$background_pid" 2>/dev/null; }
trap cleanup EXIT

fail() {
  echo "FAIL [$case_name]: $*" >&2
  exit 1
}
# run CMD...: sets $rc and $out (stdout and stderr together).
run() {
  out=$("$@" 2>&1)
  rc=$?
}
expect_rc() { [ "$rc" = "$1" ] || fail "expected exit status $1, got $rc from: ${*:2}
$out"; }
expect_out() { grep -qE -- "$1" <<<"$out" || fail "output does not match '$1':
$out"; }
expect_no_out() { grep -qE -- "$1" <<<"$out" && fail "output matches '$1' (it must not):
$out"; }
# No staging folder and no lock file of ours left in folder $1.
expect_clean() {
  local left
  left=$(ls -A "$1" | grep -E '\.fbsim-(staging-|lock$)')
  [ -z "$left" ] || fail "left behind in $1: $left"
}
expect_file() { [ "$(cat "$1")" = "$2" ] || fail "$1 changed: '$(cat "$1" 2>&1)' instead of '$2'"; }
expect_output_folder() {
  [ -f "$1/.fbsim-output.json" ] || fail "$1 has no .fbsim-output.json"
  grep -q '"state": "complete"' "$1/.fbsim-output.json" || fail "$1/.fbsim-output.json: not complete"
}
# wait_for GLOB SECONDS: until a path matching GLOB exists.
wait_for() {
  local i
  for ((i = 0; i < $2 * 10; ++i)); do
    compgen -G "$1" >/dev/null && return 0
    sleep 0.1
  done
  fail "nothing matching $1 appeared within $2 s"
}
# start_long OUT: a long stewart run in the background, once its staging folder exists.
start_long() {
  "${stewart_long[@]}" --out "$1" >"$1.log" 2>&1 &
  background_pid=$!
  wait_for ".$1.fbsim-staging-*" 60
  sleep 1  # into the simulation loop
}
# stop_long SIGNAL: sends it, waits, sets $rc and $out.
stop_long() {
  kill "-$1" "$background_pid"
  wait "$background_pid"
  rc=$?
  out=$(cat "$2.log")
  background_pid=
}

case "$case_name" in

  # Item 1: a file at --out is refused before the run and left as it was, in every scenario.
  file_refused)
    for bin in stewart arm2 arm3; do
      echo precious >"f_$bin"
      cmd=("${stewart_fast[@]}")
      [ $bin = arm2 ] && cmd=("${arm2_fast[@]}")
      [ $bin = arm3 ] && cmd=("${arm3_fast[@]}")
      run "${cmd[@]}" --out "f_$bin"
      expect_rc 1 "$bin --out f_$bin"
      expect_out "--out f_$bin: that is a file"
      expect_no_out "steps"  # refused before the run
      expect_file "f_$bin" precious
    done
    expect_clean .
    ;;

  # Item 1: a folder of the user's own files (no marker) is refused and left as it was.
  user_folder_refused)
    mkdir -p d/thesis
    echo chapter1 >d/thesis/ch1.tex
    for cmd in "${stewart_fast[*]}" "${arm2_fast[*]}" "${arm3_fast[*]}"; do
      run $cmd --out d
      expect_rc 1 "$cmd --out d"
      expect_out "--out d: that is a folder fbsim did not write \(it has no \.fbsim-output\.json\), holding 1 entry: 'thesis'"
      expect_file d/thesis/ch1.tex chapter1
    done
    [ "$(ls -A d)" = thesis ] || fail "d: $(ls -A d)"
    expect_clean .
    ;;

  # Item 1: ".", "..", "/", the current folder by name, /dev/null and "" are refused; nothing touched.
  special_paths_refused)
    mkdir -p here/sub
    echo mine >here/keep.txt
    cd here || exit 1
    run "${stewart_fast[@]}" --out .
    expect_rc 1 "--out ."
    expect_out "--out \.: names the current folder"
    run "${stewart_fast[@]}" --out ./
    expect_rc 1 "--out ./"
    run "${stewart_fast[@]}" --out ..
    expect_rc 1 "--out .."
    expect_out "--out \.\.: names a parent folder"
    run "${stewart_fast[@]}" --out sub/..
    expect_rc 1 "--out sub/.."
    run "${arm2_fast[@]}" --out /
    expect_rc 1 "--out /"
    expect_out "--out /: that is the root folder"
    run "${arm3_fast[@]}" --out "$PWD"
    expect_rc 1 "--out \$PWD"
    expect_out "fbsim did not write|current folder"
    run "${stewart_fast[@]}" --out /dev/null
    expect_rc 1 "--out /dev/null"
    expect_out "--out /dev/null: that is a character device"
    [ -c /dev/null ] || fail "/dev/null is no longer a character device"
    ls -A /dev | grep -q 'null.fbsim' && fail "something was created in /dev"
    for cmd in "${stewart_fast[*]}" "${arm2_fast[*]}" "${arm3_fast[*]}"; do
      run $cmd --out ""
      expect_rc 1 "$cmd --out ''"
      expect_out "--out '': an empty path"
      expect_no_out "steps"
    done
    expect_file keep.txt mine
    [ -d sub ] || fail "sub is gone"
    cd .. && expect_clean here && expect_clean .
    ;;

  # Item 1: the user's own res.partial (and res.failed) next to --out res are not touched.
  partial_untouched)
    mkdir res.partial res.failed
    echo mine >res.partial/notes.txt
    echo mine >res.failed/notes.txt
    run "${stewart_fast[@]}" --out res
    expect_rc 0 "--out res"
    expect_output_folder res
    expect_file res.partial/notes.txt mine
    # --keep-failed would use res.failed: refused up front, since it is not fbsim's.
    run "${stewart_fast[@]}" --keep-failed --out res
    expect_rc 1 "--keep-failed --out res"
    expect_out "--keep-failed res\.failed: that is a folder fbsim did not write"
    expect_file res.failed/notes.txt mine
    expect_clean .
    ;;

  # Item 1: a symbolic link at --out is refused, whatever it points to; its target untouched.
  symlink_refused)
    mkdir target
    echo t >target/x
    ln -s target link_dir
    ln -s target/x link_file
    ln -s /nonexistent/fbsim link_dangling
    ln -s / link_root
    for l in link_dir link_file link_dangling link_root; do
      run "${stewart_fast[@]}" --out $l
      expect_rc 1 "--out $l"
      expect_out "--out $l: that is a symbolic link"
      [ -L $l ] || fail "$l is no longer a link"
    done
    expect_file target/x t
    [ "$(ls -A target)" = x ] || fail "target: $(ls -A target)"
    expect_clean .
    ;;

  # A folder fbsim wrote is replaced as a whole by the next run; an empty folder may be used;
  # a file the user added to it makes the next run refuse.
  rerun_replaces)
    run "${stewart_fast[@]}" --out r
    expect_rc 0 "first run"
    expect_output_folder r
    [ -f r/scaled/tcac/data.csv ] || fail "r/scaled/tcac/data.csv missing"
    run "$STEWART" --t-end 0.02 --gain-set scaled --run ac --quiet --out r
    expect_rc 0 "second run"
    expect_out "outputs in r"
    [ -f r/scaled/ac/data.csv ] || fail "r/scaled/ac/data.csv missing"
    [ -e r/scaled/tcac ] && fail "r/scaled/tcac is left from the first run (replaced, not merged)"
    echo "my notes" >r/notes.txt
    run "${stewart_fast[@]}" --out r
    expect_rc 1 "run into r with notes.txt"
    expect_out "--out r: written by fbsim, but it now also holds what fbsim did not write: 'notes.txt'"
    expect_file r/notes.txt "my notes"
    [ -f r/scaled/ac/data.csv ] || fail "refused run changed r"
    mkdir e
    run "${arm2_fast[@]}" --out e
    expect_rc 0 "--out e (empty folder)"
    expect_output_folder e
    run "${arm3_fast[@]}" --out e  # another scenario may replace it too: fbsim wrote it
    expect_rc 0 "arm3 --out e"
    [ -f e/ac/data.csv ] || fail "e/ac/data.csv missing"
    expect_clean .
    ;;

  # Item 2: a second run on the same --out is refused at once while the first holds the lock;
  # the first, stopped by SIGTERM, exits 143 and leaves nothing.
  concurrent_refused)
    start_long c
    [ -f .c.fbsim-lock ] || fail "no lock file while the first run is going"
    for cmd in "${stewart_fast[*]}" "${arm2_fast[*]}"; do
      run $cmd --out c
      expect_rc 1 "second run on c"
      expect_out "--out c: another run \(pid $background_pid\) is writing to this folder now"
      expect_no_out "outputs in"
    done
    run "${stewart_fast[@]}" --out c2  # another folder is fine meanwhile
    expect_rc 0 "--out c2"
    stop_long TERM c
    expect_rc 143 "first run after SIGTERM"
    expect_out "interrupted by SIGTERM"
    expect_no_out "outputs in"
    [ -e c ] && fail "c exists after the interrupted run"
    expect_clean .
    ;;

  # Item 11: SIGINT stops a long run: exit 130, staging removed, the old outputs kept.
  sigint_cleans_up)
    run "${stewart_fast[@]}" --out s
    expect_rc 0 "first run"
    cp s/scaled/tcac/summary.json before.json
    start_long s
    stop_long INT s
    expect_rc 130 "run after SIGINT"
    expect_out "SIGINT received: stopping"
    expect_out "interrupted by SIGINT"
    cmp -s before.json s/scaled/tcac/summary.json || fail "s changed after the interrupted run"
    expect_output_folder s
    expect_clean .
    ;;

  # Item 11: SIGTERM likewise, exit 143, on a folder that did not exist.
  sigterm_cleans_up)
    start_long t
    stop_long TERM t
    expect_rc 143 "run after SIGTERM"
    expect_out "interrupted by SIGTERM"
    [ -e t ] && fail "t exists after the interrupted run"
    expect_clean .
    ;;

  # Item 11: after SIGKILL the staging folder stays (marked); the next run removes it.
  sigkill_stale_removed)
    start_long k
    stale=$(compgen -G ".k.fbsim-staging-*")
    grep -q '"state": "staging"' "$stale/.fbsim-output.json" || fail "$stale is not marked"
    stop_long KILL k
    [ -d "$stale" ] || fail "$stale vanished after SIGKILL (expected it left behind)"
    # An unmarked folder with a staging-like name is not ours: never removed.
    mkdir .k.fbsim-staging-1-0123456789abcdef
    echo mine >.k.fbsim-staging-1-0123456789abcdef/x
    run "${stewart_fast[@]}" --out k
    expect_rc 0 "next run on k"
    expect_out "removed '(\./)?$stale', left behind by an earlier run"
    [ -e "$stale" ] && fail "$stale not removed by the next run"
    expect_file .k.fbsim-staging-1-0123456789abcdef/x mine
    expect_output_folder k
    rm -r .k.fbsim-staging-1-0123456789abcdef
    expect_clean .
    ;;

  # Item 5: --plots failing keeps the complete results and exits 4, in every scenario.
  plots_fail_keeps_results)
    for bin in stewart arm2 arm3; do
      cmd=("${stewart_fast[@]}")
      [ $bin = arm2 ] && cmd=("${arm2_fast[@]}")
      [ $bin = arm3 ] && cmd=("${arm3_fast[@]}")
      run env MPLBACKEND=nonexistent "${cmd[@]}" --plots --out "p_$bin"
      expect_rc 4 "$bin --plots with an unusable matplotlib"
      expect_out "warning: --plots failed"
      expect_output_folder "p_$bin"
      [ -e "p_$bin/figures" ] && fail "p_$bin/figures: an incomplete figures folder is left"
      n=$(find "p_$bin" -name data.csv | wc -l)
      [ "$n" -ge 1 ] || fail "p_$bin holds no data.csv"
    done
    expect_clean .
    ;;

  # Item 11: exit status 2 for a command-line usage error, 0 for --help, 1 for bad input,
  # the same in every binary.
  exit_codes)
    for bin in "$STEWART" "$ARM2" "$ARM3" "$JACOBIAN"; do
      run "$bin" --no-such-option
      expect_rc 2 "$bin --no-such-option"
      run "$bin" --help
      expect_rc 0 "$bin --help"
    done
    for bin in "$STEWART" "$ARM2" "$ARM3"; do
      run "$bin" --t-end abc --out u
      expect_rc 2 "$bin --t-end abc"
      run "$bin" --config /nonexistent/config.json --out u
      expect_rc 2 "$bin --config /nonexistent"
      run "$bin" --set no_such_key=1 --out u
      expect_rc 1 "$bin --set no_such_key=1"
      expect_out "error: .*no_such_key"
    done
    run "$JACOBIAN" --pose 0 0 0
    expect_rc 2 "stewart_jacobian --pose 0 0 0"
    run "$JACOBIAN" --preset no_such_preset
    expect_rc 1 "stewart_jacobian --preset no_such_preset"
    expect_out "stewart_jacobian: error: .*no_such_preset"
    run "$JACOBIAN" --pose 0 0 nan 0 0 0
    expect_rc 1 "stewart_jacobian --pose with nan"
    [ -e u ] && fail "u was created by a refused run"
    expect_clean .
    ;;

  *)
    fail "unknown case"
    ;;
esac
echo "ok [$case_name]"
