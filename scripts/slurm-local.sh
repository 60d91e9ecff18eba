#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for running a sweep plan (`sweep --plan`) as
# a job array. No systemd: munged, slurmctld and slurmd run directly as root, with their
# configuration, state, sockets, logs and pid files in one folder this script owns
# ($SLURM_LOCAL_DIR, default /tmp/schlick-slurm).
#
#   slurm-local.sh start          install slurm-wlm and munge if missing, start the daemons,
#                                 wait until the node is idle (idempotent)
#   slurm-local.sh stop           kill the daemons started here (pid files); removes nothing else
#   slurm-local.sh status         the node as sinfo shows it; exit 1 when not running
#   slurm-local.sh submit PLAN    run each line of PLAN as one task of an `sbatch --array`,
#                                 wait until all have ended; exit 1 unless all completed
#   slurm-local.sh env            the SLURM_CONF line to use sinfo/squeue/sbatch by hand
#
# On failure one line `slurm-local: <reason>` goes to stderr and the exit status is non-zero.
# Environment: SLURM_LOCAL_DIR, SLURM_LOCAL_PORT (slurmctld's port, slurmd uses the next
# one; default 6817), SLURM_LOCAL_START_TIMEOUT (seconds, default 90),
# SLURM_LOCAL_SUBMIT_TIMEOUT (seconds, default 900).
set -uo pipefail

DIR=${SLURM_LOCAL_DIR:-/tmp/schlick-slurm}
PORT=${SLURM_LOCAL_PORT:-6817}
START_TIMEOUT=${SLURM_LOCAL_START_TIMEOUT:-90}
SUBMIT_TIMEOUT=${SLURM_LOCAL_SUBMIT_TIMEOUT:-900}
CONF=$DIR/slurm.conf
HOST=$(hostname -s)
export SLURM_CONF=$CONF

fail() {
  echo "slurm-local: $*" >&2
  exit 1
}

# The last meaningful line of a log file, for a failure message.
last_log() {
  [ -f "$1" ] || return 0
  grep -v '^\s*$' "$1" | tail -n 1 | cut -c1-300
}

alive() { # alive PIDFILE: its process runs, and is the daemon the file is named after
  [ -s "$1" ] || return 1
  local pid name
  pid=$(cat "$1")
  name=$(basename "$1" .pid)
  kill -0 "$pid" 2>/dev/null && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ]
}

install_missing() {
  local need=()
  command -v munged >/dev/null 2>&1 || need+=(munge)
  local t
  for t in slurmctld slurmd sbatch sinfo squeue scontrol; do
    if ! command -v "$t" >/dev/null 2>&1; then
      need+=(slurm-wlm)
      break
    fi
  done
  [ ${#need[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || fail "not root, cannot install ${need[*]} (apt-get install ${need[*]})"
  command -v apt-get >/dev/null 2>&1 || fail "apt-get not found, cannot install ${need[*]}"
  export DEBIAN_FRONTEND=noninteractive
  echo "slurm-local: installing ${need[*]}" >&2
  local log=$DIR/apt.log
  timeout 300 apt-get update -qq >"$log" 2>&1 || true
  # The packages' own service starts (invoke-rc.d) fail without systemd; keep them off.
  local policy=/usr/sbin/policy-rc.d added_policy=0
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod 755 "$policy" && added_policy=1
  fi
  timeout 900 apt-get install -y -qq --no-install-recommends "${need[@]}" >>"$log" 2>&1
  local rc=$?
  [ $added_policy -eq 1 ] && rm -f "$policy"
  [ $rc -eq 0 ] || fail "apt-get install ${need[*]} failed (exit $rc): $(last_log "$log")"
  for t in munged munge unmunge slurmctld slurmd sbatch sinfo squeue scontrol; do
    command -v "$t" >/dev/null 2>&1 || fail "$t still missing after apt-get install ${need[*]}"
  done
}

# cons_tres from Slurm 19.05 on; older versions have cons_res only.
select_type() {
  local v
  v=$(slurmctld -V 2>/dev/null | awk '{print $2}')
  local major=${v%%.*}
  if [ -n "$major" ] && [ "$major" -ge 19 ] 2>/dev/null; then
    echo select/cons_tres
  elif [ -n "$major" ]; then
    echo select/cons_res
  else
    # Unknown: ask for the plugin file.
    if ls /usr/lib/*/slurm-wlm/select_cons_tres.so /usr/lib/slurm*/select_cons_tres.so >/dev/null 2>&1; then
      echo select/cons_tres
    else
      echo select/cons_res
    fi
  fi
}

write_conf() {
  mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log" "$DIR/run" "$DIR/munge" "$DIR/jobs"
  chmod 700 "$DIR/munge"
  local cpus mem
  cpus=$(nproc)
  # slurmd drains a node whose RealMemory is above what it finds: leave a margin.
  mem=$(free -m | awk '/^Mem:/ {print int($2 * 0.95)}')
  [ -n "$mem" ] && [ "$mem" -gt 0 ] || mem=1000
  local tmp=$CONF.tmp.$$
  cat >"$tmp" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster, daemons run as root.
ClusterName=schlick
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool/slurmd-%n
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=$(select_type)
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
MinJobAge=600
MaxArraySize=100001
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$tmp" "$CONF"
}

start_munge() {
  alive "$DIR/run/munged.pid" && return 0
  local key=$DIR/munge/munge.key
  if [ ! -s "$key" ]; then
    if command -v mungekey >/dev/null 2>&1; then
      mungekey --create --keyfile="$key" --force >/dev/null 2>&1 ||
        dd if=/dev/urandom of="$key" bs=1 count=1024 2>/dev/null
    else
      dd if=/dev/urandom of="$key" bs=1 count=1024 2>/dev/null
    fi
    chmod 600 "$key"
  fi
  rm -f "$DIR/munge/munge.socket" "$DIR/munge/munge.socket.lock"
  local log=$DIR/log/munged.log
  munged --force --key-file="$key" --socket="$DIR/munge/munge.socket" \
    --pid-file="$DIR/run/munged.pid" --log-file="$log" \
    --seed-file="$DIR/munge/munge.seed" >>"$log" 2>&1 ||
    fail "munged failed to start: $(last_log "$log")"
  local i
  for i in $(seq 50); do
    [ -S "$DIR/munge/munge.socket" ] && break
    sleep 0.1
  done
  echo probe | munge --socket="$DIR/munge/munge.socket" 2>/dev/null |
    unmunge --socket="$DIR/munge/munge.socket" >/dev/null 2>&1 ||
    fail "munge credentials do not round-trip through munged: $(last_log "$log")"
}

start_daemon() { # start_daemon NAME
  local name=$1 pid=$DIR/run/$1.pid log=$DIR/log/$1.log
  alive "$pid" && return 0
  rm -f "$pid"
  # Both fork into the background once running; their errors before that go to the log.
  "$name" -f "$CONF" >>"$log" 2>&1 || fail "$name -f $CONF failed: $(last_log "$log")"
  local i
  for i in $(seq 100); do
    alive "$pid" && return 0
    sleep 0.1
  done
  fail "$name did not stay up: $(last_log "$log")"
}

node_state() {
  timeout 10 sinfo -h -N -n "$HOST" -o '%T' 2>/dev/null | head -n 1
}

cmd_start() {
  mkdir -p "$DIR" || fail "cannot create $DIR"
  if alive "$DIR/run/munged.pid" && alive "$DIR/run/slurmctld.pid" &&
    alive "$DIR/run/slurmd.pid"; then
    case "$(node_state)" in
    idle* | mixed* | allocated* | completing*)
      echo "slurm-local: already running ($DIR)"
      return 0
      ;;
    esac
  fi
  [ "$(id -u)" -eq 0 ] || fail "must run as root (the daemons run as SlurmUser=root)"
  install_missing
  # The configuration is rewritten only while no daemon reads it.
  if ! alive "$DIR/run/slurmctld.pid" && ! alive "$DIR/run/slurmd.pid"; then
    write_conf
  fi
  start_munge
  start_daemon slurmctld
  start_daemon slurmd
  local deadline=$((SECONDS + START_TIMEOUT)) state=""
  while [ $SECONDS -lt $deadline ]; do
    state=$(node_state)
    case "$state" in
    idle* | mixed* | allocated*)
      echo "slurm-local: running, node $HOST $state ($DIR)"
      return 0
      ;;
    down* | drain*)
      # A node left down by an earlier run (or drained): bring it back.
      timeout 10 scontrol update NodeName="$HOST" State=RESUME >/dev/null 2>&1 || true
      ;;
    esac
    alive "$DIR/run/slurmctld.pid" || fail "slurmctld exited: $(last_log "$DIR/log/slurmctld.log")"
    alive "$DIR/run/slurmd.pid" || fail "slurmd exited: $(last_log "$DIR/log/slurmd.log")"
    sleep 1
  done
  local reason
  reason=$(timeout 10 sinfo -h -N -n "$HOST" -o '%E' 2>&1 | head -n 1)
  fail "node $HOST not idle after ${START_TIMEOUT}s (state '${state:-none}'${reason:+, reason: $reason}); slurmd log: $(last_log "$DIR/log/slurmd.log")"
}

cmd_stop() {
  local name pids=()
  for name in slurmd slurmctld munged; do
    local pid=$DIR/run/$name.pid
    if alive "$pid"; then
      pids+=("$(cat "$pid")")
      kill "$(cat "$pid")" 2>/dev/null || true
    fi
  done
  local i p
  for i in $(seq 100); do
    local left=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && left=1; done
    [ $left -eq 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && kill -9 "$p" 2>/dev/null; done
  for name in slurmd slurmctld munged; do rm -f "$DIR/run/$name.pid"; done
  echo "slurm-local: stopped (${#pids[@]} daemons)"
}

cmd_status() {
  local name ok=0
  for name in munged slurmctld slurmd; do
    if alive "$DIR/run/$name.pid"; then
      echo "$name: running (pid $(cat "$DIR/run/$name.pid"))"
    else
      echo "$name: not running"
      ok=1
    fi
  done
  [ $ok -eq 0 ] && timeout 10 sinfo -N -n "$HOST"
  return $ok
}

cmd_submit() {
  local plan=${1:-}
  [ -n "$plan" ] || fail "usage: slurm-local.sh submit PLAN"
  [ -r "$plan" ] || fail "cannot read plan $plan"
  plan=$(cd "$(dirname "$plan")" && pwd)/$(basename "$plan")
  local n
  n=$(grep -c '' "$plan")
  if [ "$n" -eq 0 ]; then
    echo "slurm-local: plan is empty, nothing submitted"
    return 0
  fi
  alive "$DIR/run/slurmctld.pid" || fail "not running (slurm-local.sh start first)"
  local stamp job
  stamp=$(date +%Y%m%d-%H%M%S)-$$
  job=$DIR/jobs/plan-$stamp.sbatch
  mkdir -p "$DIR/jobs"
  cat >"$job" <<EOF
#!/bin/sh
#SBATCH --job-name=schlick-plan
#SBATCH --array=1-$n
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=$DIR/jobs/plan-$stamp-%a.out
# Task i runs line i of the plan (one self-contained sweep-job command).
sed -n "\${SLURM_ARRAY_TASK_ID}p" '$plan' | sh
EOF
  local id
  id=$(timeout 30 sbatch --parsable --chdir="$(dirname "$plan")" "$job" 2>&1) ||
    fail "sbatch $job failed: $id"
  id=${id%%;*}
  echo "slurm-local: submitted job array $id (1-$n) from $plan"
  local deadline=$((SECONDS + SUBMIT_TIMEOUT))
  while :; do
    local q
    q=$(timeout 10 squeue -h -j "$id" -o '%i' 2>/dev/null | wc -l)
    [ "$q" -eq 0 ] && break
    if [ $SECONDS -ge $deadline ]; then
      timeout 10 scancel "$id" >/dev/null 2>&1
      fail "job array $id not done after ${SUBMIT_TIMEOUT}s ($q tasks left, cancelled)"
    fi
    alive "$DIR/run/slurmctld.pid" || fail "slurmctld exited while job $id ran: $(last_log "$DIR/log/slurmctld.log")"
    sleep 2
  done
  # Finished jobs stay in slurmctld for MinJobAge seconds: read each task's end state.
  local states bad
  states=$(timeout 10 scontrol -o show job "$id" 2>/dev/null |
    sed -n 's/.*ArrayTaskId=\([^ ]*\).*JobState=\([^ ]*\).*ExitCode=\([^ ]*\).*/\1 \2 \3/p')
  [ -n "$states" ] || fail "job array $id ended but scontrol shows no task state"
  bad=$(echo "$states" | awk '$2 != "COMPLETED"')
  if [ -n "$bad" ]; then
    fail "job array $id: tasks not completed: $(echo "$bad" | tr '\n' ';') (outputs $DIR/jobs/plan-$stamp-*.out)"
  fi
  echo "slurm-local: job array $id: $(echo "$states" | wc -l) tasks completed"
}

case "${1:-}" in
start) cmd_start ;;
stop) cmd_stop ;;
status) cmd_status ;;
submit) cmd_submit "${2:-}" ;;
env) echo "export SLURM_CONF=$CONF" ;;
*)
  echo "usage: $0 start|stop|status|submit PLAN|env" >&2
  exit 2
  ;;
esac
