#!/usr/bin/env bash
# A night of runs: each run's stale stages as Slurm jobs, or (--local) through make on this machine.
#
#   scripts/nightly.sh [--local] [--bin DIR] [--config FILE]... [--set key=value]... [--poll S] RUN_DIR...
#
# Per run: asks scripts/metroloc.mk which stages are stale (its `status` target: the Makefile's own
# rule, not a second one), then submits each stale stage up to nightly.final_stage as one sbatch job
# that runs `make -f scripts/metroloc.mk RUN=... <stage>`, chained on the previous one with
# --dependency=afterok and --kill-on-invalid-dep=yes (a failed stage cancels what depends on it, in
# its run only). Resources per stage come from the nightly: section of the config (config/defaults.yaml,
# the run's config.yaml, --config, --set). Job names are <run>:<stage>, job comments the run folder,
# and each job's output goes to RUN/nightly/<stage>.log. Waits for the jobs, then prints a summary:
# what ran, what failed with its error line, what was up to date; also into RUN/nightly/summary.txt.
# A run that still has jobs in the queue is left alone. Calling it again resumes: stages that finished
# are up to date, a killed stage left no output (RUN/<stage>.tmp/ only) and is stale.
#
# --local: the same plan, each stage through the same make command, one after the other, here.
# --bin DIR: the metroloc-* executables (default: $BIN, else build/bin, as metroloc.mk).
# --config, --set: passed to every stage and to the plan (make's CONFIG= and SET=; no spaces).
# --poll S: seconds between queue polls (default 30; keep it below the cluster's MinJobAge).
# Exit: 0 every planned stage ran, 1 a stage or a run's plan failed, 2 usage error.
set -uo pipefail

HERE=$(cd "$(dirname "$0")" && pwd)
MK=$HERE/metroloc.mk
BIN=${BIN:-$HERE/../build/bin}
LOCAL=0
POLL=30
CONFIGS=()
SETS=()
RUNS=()

usage() { sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit "${1:-2}"; }
die() { echo "nightly: $*" >&2; exit 2; }

while [ $# -gt 0 ]; do
  case "$1" in
    --local) LOCAL=1 ;;
    --bin) BIN=${2:?--bin needs a folder}; shift ;;
    --config) CONFIGS+=("$(realpath -e -- "${2:?--config needs a file}")") || die "--config $2: no such file"; shift ;;
    --set) SETS+=("${2:?--set needs key=value}"); shift ;;
    --poll) POLL=${2:?--poll needs seconds}; shift ;;
    -h|--help) usage 0 ;;
    --) shift; RUNS+=("$@"); break ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) RUNS+=("$1") ;;
  esac
  shift
done
[ ${#RUNS[@]} -gt 0 ] || usage 2
for v in "${CONFIGS[@]}" "${SETS[@]}"; do
  case "$v" in *[[:space:]]*) die "'$v': no spaces in --config or --set (make splits CONFIG= and SET= on them)" ;; esac
done
[ -d "$BIN" ] || die "$BIN: no such folder (--bin or BIN=)"
BIN=$(cd "$BIN" && pwd)
[ -x "$BIN/metroloc-config" ] || die "$BIN/metroloc-config: missing"
if [ $LOCAL -eq 0 ]; then
  for t in sbatch squeue; do command -v $t >/dev/null || die "$t not found: no Slurm client here (use --local)"; done
fi
CFG_ARGS=()
for f in "${CONFIGS[@]}"; do CFG_ARGS+=(--config "$f"); done
for s in "${SETS[@]}"; do CFG_ARGS+=(--set "$s"); done
ME=$(id -un)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# The line of a log or an error output that says what went wrong: a stage's own one-line error,
# else Slurm's (time limit, scancel), else the Makefile's, else the last line that says error.
error_line() {
  local f=$1 l
  [ -s "$f" ] || { echo "(no output)"; return; }
  for re in '^metroloc-[a-z]+: error: ' 'slurmstepd[^:]*: error: \*\*\*' '^metroloc\.mk: ' '[Ee]rror'; do
    l=$(grep -E -- "$re" "$f" | tail -n 1)
    [ -n "$l" ] && { echo "$l"; return; }
  done
  grep -v '^[[:space:]]*$' "$f" | tail -n 1
}

# The stage's own exit code (make exits 2 whatever it was: 1 other, 2 config, 3 input), from make's
# "make: *** [...] Error N" line in the log.
stage_exit() {
  local n
  n=$(grep -E '^make: \*\*\* \[.*\] Error [0-9]+$' "$1" 2>/dev/null | tail -n 1 | grep -oE '[0-9]+$')
  [ -n "$n" ] && echo " (stage exit $n)"
}

# make -f metroloc.mk with a run's variables; the stage flags go to every stage it runs.
mk_args() {  # RUN [CPUS]
  local a=(-f "$MK" "RUN=$1" "BIN=$BIN" "CONFIG=${CONFIGS[*]}" "SET=${SETS[*]}")
  [ -n "${2:-}" ] && a+=("STAGE_FLAGS=--threads $2")
  printf '%q ' "${a[@]}"
}

# Per run i: RUN_DIR[i], NAME[i], STAGES_OF[i] (the stages considered, in order), PLAN_ERR[i].
# Per run i and stage s (key "i:s"): OUT (up to date, planned, ran, FAILED, not run, not built,
# queued), DETAIL, JOB, CPUS, MEM, TIME.
declare -A OUT DETAIL JOB CPUS MEM TIME JSTATE JREASON JELAPSED
JOBKEYS=()  # the keys of JOB in submission order
RUN_DIR=() NAME=() STAGES_OF=() PLAN_ERR=() PART=() ACCT=()

plan_run() {  # i
  local i=$1 run=${RUN_DIR[$1]} st rc final
  st=$(eval make -s "$(mk_args "$run")" status 2>"$TMP/err"); rc=$?
  if [ $rc -ne 0 ]; then PLAN_ERR[$i]=$(error_line "$TMP/err"); return; fi
  "$BIN/metroloc-config" --run "$run" --print "${CFG_ARGS[@]}" 2>"$TMP/err" | /usr/bin/python3 -c '
import sys, yaml
n = (yaml.load(sys.stdin, Loader=yaml.BaseLoader) or {}).get("nightly")
if not isinstance(n, dict):
    sys.exit("no nightly: section in the effective config (an older config/defaults.yaml? METROLOC_CONFIG_DIR?)")
print("final", n["final_stage"] or "-")
print("partition", n["partition"] or "-")
print("account", n["account"] or "-")
for s, r in n.items():
    if isinstance(r, dict):
        print("stage", s, r["cpus"], r["mem"], r["time"])
' >"$TMP/res" 2>>"$TMP/err" || { PLAN_ERR[$i]=$(error_line "$TMP/err"); return; }
  final=$(awk '$1=="final"{print $2}' "$TMP/res")
  PART[$i]=$(awk '$1=="partition"{print $2}' "$TMP/res")
  ACCT[$i]=$(awk '$1=="account"{print $2}' "$TMP/res")
  grep -qx "$final: .*" <<<"$st" || { PLAN_ERR[$i]="nightly.final_stage '$final' is not a stage of scripts/metroloc.mk"; return; }
  local s state blocked="" k
  while IFS=': ' read -r s state; do
    k="$i:$s"
    STAGES_OF[$i]+="$s "
    read -r _ _ CPUS[$k] MEM[$k] TIME[$k] < <(awk -v s="$s" '$1=="stage" && $2==s' "$TMP/res")
    [ -n "${TIME[$k]:-}" ] || { PLAN_ERR[$i]="the config has no nightly.$s (cpus, mem, time)"; return; }
    if [ -n "$blocked" ]; then OUT[$k]="not run"; DETAIL[$k]=$blocked
    elif [ "$state" = "up to date" ]; then OUT[$k]="up to date"
    elif [ ! -x "$BIN/metroloc-$s" ]; then OUT[$k]="not built"; DETAIL[$k]="no $BIN/metroloc-$s"; blocked="metroloc-$s is not built"
    else OUT[$k]=planned; fi
    [ "$s" = "$final" ] && break
  done <<<"$st"
}

# The job: the Makefile's target for the stage, so that the Makefile's rule decides once more
# (up to date by now: nothing to do) and runs it with its own command line.
job_script() {  # i stage
  local i=$1 s=$2 run=${RUN_DIR[$1]}
  cat <<EOF
#!/bin/bash
# scripts/nightly.sh: stage $s of $run
echo "nightly: ${NAME[$i]} $s: job \${SLURM_JOB_ID:-local} on \$(hostname) at \$(date -u +%FT%TZ)"
make $(mk_args "$run" "${CPUS[$i:$s]}") $s
rc=\$?
echo "nightly: ${NAME[$i]} $s: exit \$rc at \$(date -u +%FT%TZ)"
exit \$rc
EOF
}

log_of() { echo "${RUN_DIR[$1]}/nightly/$2.log"; }
job_of() { echo "${RUN_DIR[$1]}/nightly/$2.sh"; }
# RUN/nightly/<stage>.sh, the job, kept beside its log (a rerun by hand: bash RUN/nightly/<stage>.sh).
write_job() {  # i stage
  mkdir -p "${RUN_DIR[$1]}/nightly"
  rm -f "$(log_of "$1" "$2")"
  job_script "$1" "$2" >"$(job_of "$1" "$2")"
}

queued_jobs() {  # run: ids of this user's jobs in the queue for that run folder
  squeue -h -u "$ME" -o '%i|%k' 2>/dev/null | awk -F'|' -v r="$1" '$2==r{printf "%s ", $1}'
}

submit_run() {  # i
  local i=$1 run=${RUN_DIR[$1]} s k prev="" q out failed_submit=""
  q=$(queued_jobs "$run")
  if [ -n "$q" ]; then
    for s in ${STAGES_OF[$i]}; do k="$i:$s"; [ "${OUT[$k]}" = planned ] && { OUT[$k]=queued; DETAIL[$k]="the run has jobs in the queue: ${q% }"; }; done
    return
  fi
  for s in ${STAGES_OF[$i]}; do
    k="$i:$s"
    [ "${OUT[$k]}" = planned ] || continue
    if [ -n "$failed_submit" ]; then OUT[$k]="not run"; DETAIL[$k]="$failed_submit"; continue; fi
    write_job "$i" "$s"
    local a=(--parsable --job-name="${NAME[$i]}:$s" --comment="$run" --output="$(log_of "$i" "$s")"
             --cpus-per-task="${CPUS[$k]}" --mem="${MEM[$k]}" --time="${TIME[$k]}" --chdir="$run"
             --kill-on-invalid-dep=yes)
    [ "${PART[$i]}" != - ] && a+=(--partition="${PART[$i]}")
    [ "${ACCT[$i]}" != - ] && a+=(--account="${ACCT[$i]}")
    [ -n "$prev" ] && a+=(--dependency="afterok:$prev")
    if out=$(sbatch "${a[@]}" "$(job_of "$i" "$s")" 2>&1); then
      JOB[$k]=${out%%;*}; prev=${JOB[$k]}; JSTATE[$k]=PENDING; JOBKEYS+=("$k")
      echo "nightly: ${NAME[$i]}:$s submitted as job ${JOB[$k]}" >&2
    else
      OUT[$k]=FAILED; DETAIL[$k]="sbatch: $(tail -n 1 <<<"$out")"
      failed_submit="$s was not submitted"
    fi
  done
}

final_state() {
  case "$1" in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE) return 0 ;; esac
  return 1
}

wait_jobs() {
  local k left id st reason el line fails=0
  trap 'echo "nightly: interrupted; the jobs stay in the queue, call nightly.sh again for them" >&2; exit 130' INT TERM
  while :; do
    left=0
    if squeue --states=all -h -u "$ME" -o '%i|%T|%r|%M' >"$TMP/q" 2>"$TMP/qerr"; then fails=0
    elif [ $((fails += 1)) -lt 20 ]; then sleep "$POLL"; continue
    else  # the controller does not answer: what the logs say, for every job not seen ending
      echo "nightly: squeue failed 20 times ($(tail -n 1 "$TMP/qerr")): judging the jobs by their logs" >&2
      : >"$TMP/q"
    fi
    for k in "${JOBKEYS[@]}"; do
      final_state "${JSTATE[$k]}" && continue
      line=$(grep -m1 "^${JOB[$k]}|" "$TMP/q")
      if [ -z "$line" ]; then
        # Gone from the controller's memory (MinJobAge passed): the job's log says how it ended.
        if grep -q ": exit 0 at " "$(log_of "${k%%:*}" "${k#*:}")" 2>/dev/null; then JSTATE[$k]=COMPLETED; else JSTATE[$k]=FAILED; fi
        continue
      fi
      IFS='|' read -r id st reason el <<<"$line"
      if [ "$st" != "${JSTATE[$k]}" ]; then echo "nightly: ${NAME[${k%%:*}]}:${k#*:} job $id $st" >&2; fi
      JSTATE[$k]=$st JREASON[$k]=$reason JELAPSED[$k]=$el
      final_state "$st" || left=$((left + 1))
    done
    [ $left -eq 0 ] && break
    sleep "$POLL"
  done
  trap - INT TERM
}

# What happened to a submitted job, in the words of the summary; then what make says now.
settle_slurm() {  # i
  local i=$1 s k log
  for s in ${STAGES_OF[$i]}; do
    k="$i:$s"; [ -n "${JOB[$k]:-}" ] || continue
    log=$(log_of "$i" "$s")
    case "${JSTATE[$k]}" in
      COMPLETED) OUT[$k]=ran; DETAIL[$k]="job ${JOB[$k]}, ${JELAPSED[$k]:-?}" ;;
      CANCELLED) if [ "${JREASON[$k]:-}" = DependencyNeverSatisfied ]; then OUT[$k]="not run"; DETAIL[$k]="job ${JOB[$k]} cancelled: an upstream job failed"
                 else OUT[$k]=FAILED; DETAIL[$k]="job ${JOB[$k]} CANCELLED, log $log"$'\n'"$(error_line "$log")"; fi ;;
      *) OUT[$k]=FAILED; DETAIL[$k]="job ${JOB[$k]} ${JSTATE[$k]}$(stage_exit "$log"), log $log"$'\n'"$(error_line "$log")" ;;
    esac
  done
}

run_local() {  # i
  local i=$1 s k log rc blocked="" t0
  for s in ${STAGES_OF[$i]}; do
    k="$i:$s"; [ "${OUT[$k]}" = planned ] || continue
    if [ -n "$blocked" ]; then OUT[$k]="not run"; DETAIL[$k]="$blocked failed"; continue; fi
    write_job "$i" "$s"
    log=$(log_of "$i" "$s")
    echo "nightly: ${NAME[$i]}:$s running here, log $log" >&2
    t0=$SECONDS
    (cd "${RUN_DIR[$i]}" && bash "$(job_of "$i" "$s")") </dev/null >"$log" 2>&1; rc=$?
    if [ $rc -eq 0 ]; then OUT[$k]=ran; DETAIL[$k]="here, $((SECONDS - t0)) s"
    else OUT[$k]=FAILED; DETAIL[$k]="exit $rc$(stage_exit "$log"), log $log"$'\n'"$(error_line "$log")"; blocked=$s; fi
  done
}

# A stage reported as ran must now be up to date by the Makefile's rule.
check_with_make() {  # i
  local i=$1 st s state k
  st=$(eval make -s "$(mk_args "${RUN_DIR[$i]}")" status 2>/dev/null) || return
  while IFS=': ' read -r s state; do
    k="$i:$s"
    if [ "${OUT[$k]:-}" = ran ] && [ "$state" != "up to date" ]; then
      OUT[$k]=FAILED; DETAIL[$k]="${DETAIL[$k]}; but make still finds it stale"
    fi
  done <<<"$st"
}

for r in "${RUNS[@]}"; do
  i=${#RUN_DIR[@]}
  NAME[$i]=$(basename -- "$r")
  if [ -d "$r" ]; then RUN_DIR[$i]=$(cd "$r" && pwd); plan_run "$i"
  else RUN_DIR[$i]=$r; PLAN_ERR[$i]="$r: no such run folder"; fi
done

start=$(date -u +%FT%TZ)
for i in "${!RUN_DIR[@]}"; do
  [ -n "${PLAN_ERR[$i]:-}" ] && continue
  if [ $LOCAL -eq 1 ]; then run_local "$i"; else submit_run "$i"; fi
done
if [ $LOCAL -eq 0 ] && [ ${#JOBKEYS[@]} -gt 0 ]; then
  wait_jobs
  for i in "${!RUN_DIR[@]}"; do [ -z "${PLAN_ERR[$i]:-}" ] && settle_slurm "$i"; done
fi
for i in "${!RUN_DIR[@]}"; do [ -z "${PLAN_ERR[$i]:-}" ] && check_with_make "$i"; done

# The summary: a header with the counts, then one line per run and stage (the failures' error
# line under them), the same lines for each run in RUN/nightly/summary.txt.
declare -A COUNT
rows="" W=3
for n in "${NAME[@]}"; do [ ${#n} -gt $W ] && W=${#n}; done
row() { printf "%-${W}s %-9s %-11s %s" "$@"; }
more() { printf "%$((W + 23))s%s" "" "$1"; }
for i in "${!RUN_DIR[@]}"; do
  runrows=""
  if [ -n "${PLAN_ERR[$i]:-}" ]; then
    COUNT[FAILED]=$((${COUNT[FAILED]:-0} + 1))
    runrows+=$(row "${NAME[$i]}" plan FAILED "the run was not planned, nothing submitted")$'\n'
    runrows+=$(more "${PLAN_ERR[$i]}")$'\n'
  else
    for s in ${STAGES_OF[$i]}; do
      k="$i:$s"
      COUNT[${OUT[$k]}]=$((${COUNT[${OUT[$k]}]:-0} + 1))
      first=${DETAIL[$k]:-}; rest=""
      [[ "$first" == *$'\n'* ]] && { rest=${first#*$'\n'}; first=${first%%$'\n'*}; }
      runrows+=$(row "${NAME[$i]}" "$s" "${OUT[$k]}" "$first")$'\n'
      [ -n "$rest" ] && runrows+=$(more "$rest")$'\n'
    done
  fi
  rows+=$runrows
  if [ -d "${RUN_DIR[$i]}" ]; then
    mkdir -p "${RUN_DIR[$i]}/nightly"
    printf 'nightly %s (%s)\n%s' "$start" "$([ $LOCAL -eq 1 ] && echo local || echo slurm)" "$runrows" >"${RUN_DIR[$i]}/nightly/summary.txt"
  fi
done
counts=""
for o in ran FAILED "not run" "up to date" "not built" queued; do
  [ -n "${COUNT[$o]:-}" ] && counts+="${counts:+, }${COUNT[$o]} $o"
done
echo "== nightly summary: ${#RUN_DIR[@]} run$([ ${#RUN_DIR[@]} -eq 1 ] || echo s), started $start, ended $(date -u +%FT%TZ) ($([ $LOCAL -eq 1 ] && echo local || echo slurm)): $counts"
row run stage outcome detail; echo
printf '%s' "$rows"
[ -z "${COUNT[FAILED]:-}" ] && [ -z "${COUNT[queued]:-}" ]
