#!/usr/bin/env bash
# start-cluster.sh DIR
# Start a self-contained one-node Slurm cluster (munged + slurmctld + slurmd)
# entirely under DIR, as root, without systemd, on loopback and non-default
# ports. Requires Debian packages slurm-wlm and munge (Slurm 22.05, munge 0.5.15).
# On success prints the environment line to use (also written to DIR/env.sh):
#   export SLURM_CONF=DIR/etc/slurm.conf
# Optional env: SLURMCTLD_PORT, SLURMD_PORT (default: free ports picked at
# random from 20000-39999), START_TIMEOUT (seconds per daemon, default 60),
# SLURM_EXTRA_CONF (lines appended to slurm.conf).
# Stop with: stop-cluster.sh DIR
set -euo pipefail

die() { echo "start-cluster: ERROR: $*" >&2; exit 1; }
log() { echo "start-cluster: $*" >&2; }

[ $# -eq 1 ] && [ -n "$1" ] || die "usage: $0 DIR"
[ "$(id -u)" -eq 0 ] || die "must run as root"
for b in munged mungekey munge unmunge slurmctld slurmd sinfo scontrol ss; do
    command -v "$b" >/dev/null 2>&1 || die "missing $b (apt-get install slurm-wlm munge iproute2)"
done

mkdir -p "$1"
BASE=$(cd "$1" && pwd -P)
case "$BASE" in *[[:space:]]*) die "DIR must not contain whitespace (slurm.conf paths)";; esac
ETC=$BASE/etc            # slurm.conf
MUNGE=$BASE/munge        # munge key, socket, pid, log, seed
STATE=$BASE/state        # StateSaveLocation
SPOOL=$BASE/spool        # SlurmdSpoolDir
LOGS=$BASE/log
RUN=$BASE/run            # pid files
CONF=$ETC/slurm.conf
SOCK=$MUNGE/munge.socket
TIMEOUT=${START_TIMEOUT:-60}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)

# pid_alive PIDFILE: true if the pid in PIDFILE is a live (non-zombie) process.
pid_alive() {
    local pid st
    [ -s "$1" ] || return 1
    pid=$(tr -dc 0-9 < "$1"); [ -n "$pid" ] || return 1
    [ -r "/proc/$pid/stat" ] || return 1
    st=$(sed 's/^.*) //' "/proc/$pid/stat" | cut -d' ' -f1)
    [ "$st" != Z ] && [ "$st" != X ]
}

# Already running here?
n_alive=0
for p in "$RUN/munged.pid" "$RUN/slurmctld.pid" "$RUN/slurmd.pid"; do
    if pid_alive "$p"; then n_alive=$((n_alive + 1)); fi
done
if [ "$n_alive" -eq 3 ]; then
    log "cluster in $BASE already running"
    echo "export SLURM_CONF=$CONF"
    exit 0
elif [ "$n_alive" -gt 0 ]; then
    die "cluster in $BASE partly running ($n_alive/3 daemons); run stop-cluster.sh $BASE first"
fi

# On any failure after this point, show logs and stop what we started.
on_fail() {
    local rc=$?
    [ $rc -eq 0 ] && return
    log "start failed (rc=$rc); log tails:"
    for f in "$MUNGE/munged.log" "$LOGS/slurmctld.log" "$LOGS/slurmd.log"; do
        [ -f "$f" ] && { echo "== $f" >&2; tail -n 20 "$f" >&2; }
    done
    if [ -x "$HERE/stop-cluster.sh" ]; then "$HERE/stop-cluster.sh" "$BASE" >&2 || true; fi
}
trap on_fail EXIT

# munged requires execute permission for everyone on every directory leading
# to its socket ("Socket is inaccessible: execute permissions for all required").
chmod 0711 "$BASE"
mkdir -p "$ETC" "$MUNGE" "$STATE" "$SPOOL" "$LOGS" "$RUN"
chmod 0755 "$ETC" "$MUNGE" "$LOGS" "$RUN"
chmod 0700 "$STATE" "$SPOOL"

# ---------------------------------------------------------------- ports
port_free() { [ -z "$(ss -Htan "( sport = :$1 )" 2>/dev/null)" ]; }
pick_port() {
    local p i
    for i in $(seq 1 200); do
        p=$(( 20000 + RANDOM % 20000 ))
        [ "$p" = "${2:-}" ] && continue
        if port_free "$p"; then echo "$p"; return 0; fi
    done
    die "no free port found"
}
CTLD_PORT=${SLURMCTLD_PORT:-$(pick_port ctld)}
SLURMD_PORT=${SLURMD_PORT:-$(pick_port slurmd "$CTLD_PORT")}
[ "$CTLD_PORT" != "$SLURMD_PORT" ] || die "SLURMCTLD_PORT and SLURMD_PORT must differ"
port_free "$CTLD_PORT" || die "port $CTLD_PORT in use"
port_free "$SLURMD_PORT" || die "port $SLURMD_PORT in use"

# ---------------------------------------------------------------- slurm.conf
# slurmctld checks that the short hostname equals the SlurmctldHost name, and
# slurmd finds its NodeName by the short hostname: use the real one, but give
# explicit loopback addresses (SlurmctldHost=...(127.0.0.1), NodeAddr=127.0.0.1).
HOST=$(hostname -s)
# CommunicationParameters=NoCtldInAddrAny,NoInAddrAny make slurmctld/slurmd/srun
# bind to the address their own hostname resolves to (not to SlurmctldHost's
# or NodeAddr's address). That is loopback only if the hostname resolves to
# 127.x (Debian's /etc/hosts: "127.0.1.1 host"; here "127.0.0.1 vm"). If it
# does not resolve at all, slurmctld dies with "fatal: slurm_init_msg_engine_port
# error Address family not supported by protocol". Otherwise fall back to
# binding 0.0.0.0 (unless SLURM_LOOPBACK_ONLY=1, then fail).
HOST_IP=$(getent ahostsv4 "$HOST" 2>/dev/null | awk 'NR==1 {print $1}' || true)
case "$HOST_IP" in
    127.*) COMM_PARAMS="CommunicationParameters=NoCtldInAddrAny,NoInAddrAny"; BIND=$HOST_IP ;;
    *)  [ "${SLURM_LOOPBACK_ONLY:-0}" = 1 ] && \
            die "hostname $HOST resolves to '${HOST_IP:-nothing}', not 127.x: cannot bind loopback-only"
        log "warning: hostname $HOST resolves to '${HOST_IP:-nothing}', not 127.x; daemons will listen on 0.0.0.0"
        COMM_PARAMS="#CommunicationParameters=NoCtldInAddrAny,NoInAddrAny (hostname not loopback)"
        BIND=0.0.0.0 ;;
esac
cat > "$CONF" <<EOF
# Generated by start-cluster.sh for $BASE
ClusterName=proto
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
# Bind to the hostname's address (127.x) instead of 0.0.0.0.
$COMM_PARAMS
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$STATE
SlurmdSpoolDir=$SPOOL
SlurmctldPidFile=$RUN/slurmctld.pid
SlurmdPidFile=$RUN/slurmd.pid
SlurmctldLogFile=$LOGS/slurmctld.log
SlurmdLogFile=$LOGS/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$ETC/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
# keep finished jobs visible to squeue -t all / scontrol show job for 1 h
MinJobAge=3600
# start jobs as soon as resources free up (default delay is up to 3 s)
SchedulerParameters=batch_sched_delay=0
KillWait=5
MailProg=/bin/true
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$HOST NodeAddr=127.0.0.1 NodeHostname=$HOST CPUs=2 RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
# extra lines, e.g. SLURM_EXTRA_CONF='DependencyParameters=kill_invalid_depend'
[ -z "${SLURM_EXTRA_CONF:-}" ] || printf '%s\n' "$SLURM_EXTRA_CONF" >> "$CONF"
: > "$ETC/plugstack.conf"     # keep /etc/slurm/plugstack.conf out of it
chmod 0644 "$CONF" "$ETC/plugstack.conf"
export SLURM_CONF=$CONF
echo "export SLURM_CONF=$CONF" > "$BASE/env.sh"

# wait_for [-p PIDFILE] SECONDS DESCRIPTION CMD...: poll CMD every 0.2 s;
# with -p, give up at once if the daemon in PIDFILE has died.
wait_for() {
    local pf=""
    if [ "$1" = -p ]; then pf=$2; shift 2; fi
    local t=$1 what=$2; shift 2
    local end=$(( $(date +%s) + t ))
    until "$@" >/dev/null 2>&1; do
        [ "$(date +%s)" -lt "$end" ] || die "timed out after ${t}s waiting for $what"
        if [ -n "$pf" ] && ! pid_alive "$pf"; then die "daemon of $pf died while waiting for $what"; fi
        sleep 0.2
    done
}

# ---------------------------------------------------------------- munge
if [ ! -s "$MUNGE/munge.key" ]; then
    mungekey --create --keyfile="$MUNGE/munge.key"
fi
chmod 0400 "$MUNGE/munge.key"
rm -f "$SOCK" "$SOCK.lock"
# munged refuses a socket below a directory that is not o+x ("Socket is
# inaccessible: execute permissions for all required on ..."), e.g. /root/x.
# --force turns that into a warning; fine here since every client is root.
MUNGE_FORCE=()
d=$(dirname "$BASE")
while [ "$d" != / ]; do
    if [ $(( 0$(stat -c %a "$d") & 01 )) -eq 0 ]; then
        log "warning: $d is not world-executable; starting munged with --force"
        MUNGE_FORCE=(--force); break
    fi
    d=$(dirname "$d")
done
munged "${MUNGE_FORCE[@]}" --origin=127.0.0.1 --key-file="$MUNGE/munge.key" --socket="$SOCK" \
       --pid-file="$RUN/munged.pid" --log-file="$MUNGE/munged.log" \
       --seed-file="$MUNGE/munged.seed"
munge_ok() { munge -n -S "$SOCK" | unmunge -S "$SOCK"; }
wait_for -p "$RUN/munged.pid" "$TIMEOUT" "munged" munge_ok
log "munged pid $(cat "$RUN/munged.pid"), socket $SOCK"

# ---------------------------------------------------------------- slurmctld
# -i: ignore unreadable state files (only matters on restart in the same DIR)
slurmctld -f "$CONF" -i
wait_for "$TIMEOUT" "slurmctld pid file" pid_alive "$RUN/slurmctld.pid"
wait_for -p "$RUN/slurmctld.pid" "$TIMEOUT" "slurmctld to answer ping" sh -c 'scontrol ping | grep -q UP'
log "slurmctld pid $(cat "$RUN/slurmctld.pid"), listening on $BIND:$CTLD_PORT"

# ---------------------------------------------------------------- slurmd
slurmd -f "$CONF" -N "$HOST"
wait_for "$TIMEOUT" "slurmd pid file" pid_alive "$RUN/slurmd.pid"
node_idle() { sinfo -h -n "$HOST" -o %T | grep -qx idle; }
wait_for -p "$RUN/slurmd.pid" "$TIMEOUT" "node $HOST to become idle" node_idle
log "slurmd pid $(cat "$RUN/slurmd.pid"), listening on $BIND:$SLURMD_PORT; node $HOST idle"

trap - EXIT
echo "export SLURM_CONF=$CONF"
