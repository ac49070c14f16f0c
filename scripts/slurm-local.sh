#!/usr/bin/env bash
# A single-node Slurm on this machine, from Debian's packages, for tests/slurm.rs and for
# trying `rotorsweep submit` by hand (recipe and pitfalls: shared/SLURM-NOTES.md).
#
#   scripts/slurm-local.sh up       install (apt) if needed, start munged, slurmctld, slurmd;
#                                   returns once the node is idle (about 1 s after install)
#   scripts/slurm-local.sh down     stop the daemons that `up` started, by pid, and wait for them
#   scripts/slurm-local.sh status   say what runs
#
# Runs as root (apt-get, munged as user munge). State, spool, logs and the pid files live in
# $SLURM_BASE (default /tmp/rotorsweep-slurm). `down` stops only daemons whose pid files are
# there: slurmctld and slurmd write theirs there (slurm.conf says so), and munged's pid is
# copied there only when `up` started it. /etc/slurm/slurm.conf is written with a marker line;
# one without the marker (another cluster's) is never overwritten.
set -euo pipefail

BASE=${SLURM_BASE:-/tmp/rotorsweep-slurm}
CONF=/etc/slurm/slurm.conf
MARK="# written by rotorsweep scripts/slurm-local.sh"
export DEBIAN_FRONTEND=noninteractive

die() { echo "slurm-local.sh: $*" >&2; exit 1; }

# alive PID: the process exists and is not a zombie (kill -0 succeeds on a zombie).
alive() {
  [ -n "$1" ] && [ -r "/proc/$1/stat" ] || return 1
  local st; st=$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null) || return 1
  [ "$st" != Z ]
}
pid_of() { [ -s "$1" ] && cat "$1" || true; }

# Waits up to $2 seconds for pid $1 to end.
wait_gone() {
  local i
  for i in $(seq 1 $(( $2 * 10 ))); do alive "$1" || return 0; sleep 0.1; done
  return 1
}

up() {
  [ "$(id -u)" = 0 ] || die "up needs root (apt-get, munged as user munge)"
  if [ ! -x /usr/sbin/slurmctld ] || [ ! -x /usr/sbin/slurmd ] || [ ! -x /usr/sbin/munged ]; then
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurmctld slurmd munge
  fi
  for d in slurmctld slurmd; do
    local mine; mine=$(pid_of "$BASE/$d.pid")
    for p in $(pgrep -x "$d" || true); do
      # a daemonizing start leaves <defunct> processes for about 2 s: not a daemon
      [ "$p" = "$mine" ] || ! alive "$p" || die "a $d this script did not start is running (pid $p): stop it first, or use that cluster"
    done
  done
  if [ -e "$CONF" ] && ! grep -qxF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script: not overwriting another cluster's configuration"
  fi

  # munge: the key (the postinst makes one), its socket folder (systemd's RuntimeDirectory),
  # and the daemon as user munge (as root it refuses its log file).
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
    chown munge:munge /etc/munge/munge.key
    chmod 400 /etc/munge/munge.key
  fi
  mkdir -p /run/munge && chown munge:munge /run/munge && chmod 755 /run/munge
  mkdir -p "$BASE"/{state,spool,log}
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 1 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
    cp /run/munge/munged.pid "$BASE/munged.pid"
  fi
  munge -n | unmunge >/dev/null || die "munge does not work (see /var/log/munge/munged.log)"

  local h c m
  h=$(hostname -s); c=$(nproc); m=$(( $(free -m | awk '/^Mem:/{print $7}') * 9 / 10 ))
  mkdir -p /etc/slurm
  cat > "$CONF.tmp" <<CONF
$MARK
# (single node; base folder $BASE). Removed by nothing: harmless while no daemon runs.
ClusterName=local
SlurmctldHost=$h
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SlurmctldPidFile=$BASE/slurmctld.pid
SlurmdPidFile=$BASE/slurmd.pid
StateSaveLocation=$BASE/state
SlurmdSpoolDir=$BASE/spool
SlurmctldLogFile=$BASE/log/slurmctld.log
SlurmdLogFile=$BASE/log/slurmd.log
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=100000
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=$h CPUs=$c RealMemory=$m State=UNKNOWN
PartitionName=debug Nodes=$h Default=YES MaxTime=INFINITE State=UP
CONF
  mv "$CONF.tmp" "$CONF"

  # Both daemonize and write their pid files; a second slurmctld would take over the first
  # ("killing old slurmctld"), hence the guards.
  alive "$(pid_of "$BASE/slurmctld.pid")" || /usr/sbin/slurmctld
  alive "$(pid_of "$BASE/slurmd.pid")" || /usr/sbin/slurmd
  local st=""
  for _ in $(seq 1 120); do
    st=$(sinfo -h -o %T 2>/dev/null || true)
    [ "$st" = idle ] && break
    sleep 0.25
  done
  if [ "$st" != idle ]; then
    tail -n 20 "$BASE/log/slurmctld.log" "$BASE/log/slurmd.log" >&2 || true
    die "the node did not become idle in 30 s (state: '${st:-none}'); logs above"
  fi
  echo "slurm-local.sh: up: node $h idle ($c CPUs), base $BASE"
}

down() {
  local d p left=""
  for d in slurmd slurmctld; do
    p=$(pid_of "$BASE/$d.pid")
    if alive "$p"; then kill -TERM "$p"; wait_gone "$p" 20 || left="$left $d($p)"; fi
  done
  p=$(pid_of "$BASE/munged.pid")
  if alive "$p"; then
    kill -TERM "$p"; wait_gone "$p" 10 || left="$left munged($p)"
  fi
  rm -f "$BASE/munged.pid"
  [ -z "$left" ] || die "still running after SIGTERM:$left"
  echo "slurm-local.sh: down: the daemons started from $BASE are stopped"
}

status() {
  local d p
  for d in munged slurmctld slurmd; do
    p=$(pid_of "$BASE/$d.pid")
    if alive "$p"; then echo "$d: running (pid $p)"; else echo "$d: not started by this script"; fi
  done
  sinfo 2>/dev/null || echo "sinfo: no controller answers"
}

case "${1:-}" in
  up) up ;;
  down) down ;;
  status) status ;;
  *) echo "usage: $0 up|down|status" >&2; exit 2 ;;
esac
