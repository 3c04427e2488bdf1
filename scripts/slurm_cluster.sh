#!/usr/bin/env bash
# A real single-node SLURM cluster on this Debian machine, for the SLURM end-to-end tests
# (tests/test_slurm.py) and the SLURM scaling benchmark:
#   bash scripts/slurm_cluster.sh start    # install (once), write the config, start the daemons
#   bash scripts/slurm_cluster.sh status   # exit 0 when the controller answers and the node is up
#   bash scripts/slurm_cluster.sh stop     # stop the daemons, remove the config `start` wrote
#   bash scripts/slurm_cluster.sh forget-jobs  # restart the controller without its job records
#                                          # (slurmctld -c: a controller that lost its state)
# Needs root and apt-get (Debian's slurmctld, slurmd, slurm-client and munge packages). The
# daemons are started by hand, without systemd; controller and node listen on 127.0.0.1 only,
# so no test traffic leaves the machine. No accounting (no slurmdbd): job status comes from
# squeue, and finished jobs stay visible to it for MinJobAge = 300 s (SLURM's own default; the
# executor plugin polls at most every 180 s, so a finished job is always seen once).
# `start` is idempotent: it skips what is installed and running. It refuses to overwrite a
# slurm.conf that it did not write (a real cluster's).
set -euo pipefail

CONF_DIR=/etc/slurm
CONF="$CONF_DIR/slurm.conf"
MARK="# written by ihs-vortex scripts/slurm_cluster.sh"
STATE=/var/lib/slurm
LOGS=/var/log/slurm
RUN=/run/slurm
PACKAGES=(slurmctld slurmd slurm-client munge)
PARTITION=debug           # the one partition (also the default)
MIN_JOB_AGE=300           # s a finished job stays in squeue (the status query needs >= 180 s)
WAIT_S=30                 # how long `start` waits for the node to come up

log() { printf '[slurm_cluster] %s\n' "$*" >&2; }
die() { log "error: $*"; exit 2; }

need_root_and_apt() {
  [ "$(id -u)" = 0 ] || die "must run as root to install and start SLURM (uid is $(id -u)); on a real cluster use its SLURM instead"
  command -v apt-get >/dev/null 2>&1 || die "apt-get not found: this script sets up SLURM on Debian only"
}

missing_packages() {
  local p
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}

install_packages() {
  local missing
  missing="$(missing_packages)"
  [ -z "$missing" ] && return 0
  log "installing Debian packages: $(echo $missing)"
  # the packages' service start-ups are refused (no systemd here): we start the daemons below
  apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}" \
    >/dev/null || die "apt-get install ${PACKAGES[*]} failed"
}

# The node line from slurmd -C (CPUs, sockets, cores, memory as slurmd sees them), bound to
# the loopback address.
node_line() {
  local line
  line="$(slurmd -C | head -n 1)"
  case "$line" in NodeName=*) ;; *) die "slurmd -C printed no node line: $line" ;; esac
  echo "$line NodeAddr=127.0.0.1 NodeHostname=$(hostname -s) State=UNKNOWN"
}

write_conf() {
  if [ -e "$CONF" ] && ! head -n 1 "$CONF" | grep -qF "$MARK"; then
    die "$CONF exists and was not written by this script (a real cluster's?): not touching it"
  fi
  mkdir -p "$CONF_DIR" "$STATE/slurmctld" "$STATE/slurmd" "$LOGS" "$RUN"
  local new
  new="$(cat <<EOF
$MARK; rewritten by each 'start'
ClusterName=ihs
SlurmctldHost=localhost(127.0.0.1)
# bind the daemons to the addresses above (127.0.0.1), not to every interface
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmctldPort=6817
SlurmdPort=6818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$STATE/slurmctld
SlurmdSpoolDir=$STATE/slurmd
SlurmctldPidFile=$RUN/slurmctld.pid
SlurmdPidFile=$RUN/slurmd.pid
SlurmctldLogFile=$LOGS/slurmctld.log
SlurmdLogFile=$LOGS/slurmd.log
# no cgroups in a container: track job processes through /proc, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
# MPI through srun: MPICH (the mpich wheel) speaks PMI-2. With 'none', srun -n 2 would start
# two one-rank singletons.
MpiDefault=pmi2
# one core per task, several jobs per node
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# no accounting storage (no slurmdbd): status through squeue
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=$MIN_JOB_AGE
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=10
$(node_line)
PartitionName=$PARTITION Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
)"
  if [ ! -e "$CONF" ] || [ "$new" != "$(cat "$CONF")" ]; then
    printf '%s\n' "$new" > "$CONF"
    log "wrote $CONF"
  fi
}

pid_alive() {   # pid_alive PIDFILE
  [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null
}

start_munge() {
  local pidfile=/run/munge/munged.pid
  pid_alive "$pidfile" && return 0
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile=/etc/munge/munge.key
  fi
  chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  runuser -u munge -- /usr/sbin/munged --pid-file="$pidfile"
  log "munged started"
}

start_daemons() {
  start_munge
  if ! pid_alive "$RUN/slurmctld.pid"; then
    slurmctld
    log "slurmctld started"
  fi
  if ! pid_alive "$RUN/slurmd.pid"; then
    slurmd
    log "slurmd started"
  fi
}

node_state() {
  sinfo -h -N -o '%T' 2>/dev/null | head -n 1
}

status() {
  pid_alive "$RUN/slurmctld.pid" || { log "slurmctld is not running"; return 1; }
  pid_alive "$RUN/slurmd.pid" || { log "slurmd is not running"; return 1; }
  local state
  state="$(node_state)"
  case "$state" in
    idle*|mix*|alloc*|allocated*|completing*) echo "up: partition $PARTITION, node $state"; return 0 ;;
    *) log "the node is not up (state '${state:-no answer from slurmctld}')"; return 1 ;;
  esac
}

start() {
  need_root_and_apt
  local t0=$SECONDS
  install_packages
  write_conf
  start_daemons
  local waited=0
  until status >/dev/null 2>&1; do
    if [ "$waited" -ge "$((WAIT_S * 10))" ]; then
      log "the node did not come up within $WAIT_S s; logs: $LOGS/slurmctld.log, $LOGS/slurmd.log"
      tail -n 5 "$LOGS/slurmctld.log" "$LOGS/slurmd.log" >&2 || true
      exit 1
    fi
    sleep 0.1; waited=$((waited + 1))
  done
  # a node left DOWN by an earlier unclean stop is resumed (ReturnToService covers most cases)
  log "up after $((SECONDS - t0)) s: $(status)"
}

stop_one() {   # stop_one NAME PIDFILE
  pid_alive "$2" || return 0
  local pid
  pid="$(cat "$2")"
  kill "$pid"
  for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || { log "$1 stopped"; return 0; }; sleep 0.1; done
  log "$1 (pid $pid) did not stop within 10 s"; return 1
}

stop() {
  [ "$(id -u)" = 0 ] || die "must run as root to stop the daemons"
  stop_one slurmd "$RUN/slurmd.pid"
  stop_one slurmctld "$RUN/slurmctld.pid"
  stop_one munged /run/munge/munged.pid
  # No config without its controller: with a slurm.conf naming a controller that does not
  # answer, every SLURM client call (scontrol, sinfo) waits MessageTimeout (10 s) - and so does
  # every snakemake start-up, local runs included, because snakemake imports the SLURM executor
  # plugin, which runs `scontrol show config` at import. Without a config they fail in ~3 ms.
  if [ -e "$CONF" ] && head -n 1 "$CONF" | grep -qF "$MARK"; then
    rm -f "$CONF"
    log "removed $CONF"
  fi
}

# What a controller restart that lost its saved state does to the jobs: they vanish from
# squeue without an end state (the SLURM test of a job that vanishes, tests/test_slurm.py).
forget_jobs() {
  [ "$(id -u)" = 0 ] || die "must run as root to restart slurmctld"
  stop_one slurmctld "$RUN/slurmctld.pid"
  slurmctld -c
  log "slurmctld restarted without its job records (-c)"
  local waited=0
  until status >/dev/null 2>&1; do
    [ "$waited" -ge "$((WAIT_S * 10))" ] && { log "the node did not come back within $WAIT_S s"; exit 1; }
    sleep 0.1; waited=$((waited + 1))
  done
}

case "${1:-}" in
  start) start ;;
  forget-jobs) forget_jobs ;;
  stop) stop ;;
  status) status ;;
  *) echo "usage: $0 {start|stop|status|forget-jobs}" >&2; exit 2 ;;
esac
