#!/usr/bin/env bash
# stop-cluster.sh DIR
# Stop the cluster started by start-cluster.sh DIR: cancel its jobs, then stop
# slurmd, slurmctld and munged by the PIDs in DIR/run/*.pid, then any
# slurmstepd left over from this cluster (found by PID: /proc/PID/exe is
# slurmstepd and it has a file open under DIR). Never kills by name.
# Safe to run more than once; DIR is left in place (delete it yourself).
set -uo pipefail

log() { echo "stop-cluster: $*" >&2; }
[ $# -eq 1 ] && [ -n "$1" ] || { echo "usage: $0 DIR" >&2; exit 2; }
[ -d "$1" ] || { log "$1: no such directory, nothing to stop"; exit 0; }
BASE=$(cd "$1" && pwd -P)
RUN=$BASE/run
CONF=$BASE/etc/slurm.conf
export SLURM_CONF=$CONF
GRACE=${STOP_TIMEOUT:-15}

# live PID (not a zombie: PID 1 here reaps orphans only after a few seconds)
alive() {
    local st
    [ -r "/proc/$1/stat" ] || return 1
    st=$(sed 's/^.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1)
    [ -n "$st" ] && [ "$st" != Z ] && [ "$st" != X ]
}
# start time (clock ticks since boot) of a PID: tells a reused PID apart
starttime() { sed 's/^.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f20; }
pid_of() { [ -s "$1" ] && tr -dc 0-9 < "$1"; }

# kill_pid PID WHAT: SIGTERM, wait up to GRACE s, then SIGKILL.
kill_pid() {
    local pid=$1 what=$2 i
    alive "$pid" || return 0
    log "stopping $what (pid $pid)"
    kill -TERM "$pid" 2>/dev/null
    for ((i = 0; i < GRACE * 5; i++)); do
        alive "$pid" || return 0
        sleep 0.2
    done
    log "$what (pid $pid) still alive after ${GRACE}s, sending SIGKILL"
    kill -KILL "$pid" 2>/dev/null
    for ((i = 0; i < 25; i++)); do alive "$pid" || return 0; sleep 0.2; done
    log "WARNING: $what (pid $pid) did not die"
    return 1
}

# exe_is PID NAME: /proc/PID/exe is the NAME binary. Debian's slurm binaries
# are alternatives: /usr/sbin/slurmd -> /etc/alternatives/slurmd -> slurmd-wlm.
exe_is() {
    local exe want
    exe=$(readlink "/proc/$1/exe" 2>/dev/null) || return 1
    exe=${exe% (deleted)}
    want=$(readlink -f "/usr/sbin/$2" 2>/dev/null || echo "/usr/sbin/$2")
    [ "$exe" = "$want" ] || [ "$exe" = "/usr/sbin/$2" ] || [ "$exe" = "/usr/sbin/$2-wlm" ]
}

# Is the pid in a pid file really this cluster's daemon? (guards against a
# stale pid file whose pid was reused): right binary, command line names DIR.
ours() { # ours PID NAME
    local pid=$1
    alive "$pid" || return 1
    exe_is "$pid" "$2" || return 1
    tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null | grep -qF "$BASE"
}

# Processes that are slurmstepd with a file (spool socket, log) open under DIR.
stepds() {
    local d pid
    for d in /proc/[0-9]*; do
        pid=${d#/proc/}
        exe_is "$pid" slurmstepd || continue
        if ls -l "$d/fd" 2>/dev/null | grep -qF -- "-> $BASE/"; then echo "$pid"; fi
    done
}

# descendants PID...: all live descendants of the given PIDs.
descendants() {
    [ $# -gt 0 ] || return 0
    local f pid ppid list=" $* " changed=1 out=""
    while [ $changed -eq 1 ]; do
        changed=0
        for f in /proc/[0-9]*/stat; do
            pid=${f#/proc/}; pid=${pid%/stat}
            case "$list" in *" $pid "*) continue ;; esac
            ppid=$(sed 's/^.*) //' "$f" 2>/dev/null | cut -d' ' -f2) || continue
            case "$list" in *" $ppid "*) list="$list$pid "; out="$out $pid"; changed=1 ;; esac
        done
    done
    echo $out
}

rc=0
CTLD=$(pid_of "$RUN/slurmctld.pid" || true)
SLURMD=$(pid_of "$RUN/slurmd.pid" || true)
MUNGED=$(pid_of "$RUN/munged.pid" || true)

# 1. Cancel all jobs while the controller still runs, so steps end cleanly.
JOBPIDS=""
if [ -n "$CTLD" ] && ours "$CTLD" slurmctld && [ -f "$CONF" ] \
   && [ -n "$MUNGED" ] && ours "$MUNGED" munged; then
    if [ -n "$SLURMD" ] && ours "$SLURMD" slurmd; then
        # PIDs of job processes, as tracked by slurmd (fallback sweep below)
        # (kept as PID:STARTTIME so a PID reused meanwhile is not killed)
        for pid in $(timeout 10 scontrol listpids 2>/dev/null | awk 'NR>1 && $1 ~ /^[0-9]+$/ {print $1}'); do
            JOBPIDS="$JOBPIDS $pid:$(starttime "$pid")"
        done
    fi
    jobs=$(timeout 10 squeue -h -t PD,R,CG,S,CF,RQ,RS,RH,SI,SO,ST -o %A 2>/dev/null | sort -u)
    if [ -n "$jobs" ]; then
        log "cancelling jobs: $(echo $jobs)"
        timeout 10 scancel $jobs 2>/dev/null
        for ((i = 0; i < GRACE * 5; i++)); do
            [ -z "$(timeout 5 squeue -h -t R,CG,CF,SO,ST -o %A 2>/dev/null)" ] && break
            sleep 0.2
        done
    fi
fi

# 2. Daemons, by PID, in reverse start order.
if [ -n "$SLURMD" ]; then
    if ours "$SLURMD" slurmd; then kill_pid "$SLURMD" slurmd || rc=1
    elif alive "$SLURMD"; then log "pid $SLURMD in slurmd.pid is not this cluster's slurmd; left alone"; fi
fi
if [ -n "$CTLD" ]; then
    if ours "$CTLD" slurmctld; then kill_pid "$CTLD" slurmctld || rc=1
    elif alive "$CTLD"; then log "pid $CTLD in slurmctld.pid is not this cluster's slurmctld; left alone"; fi
fi

# 3. Leftover job steps (slurmstepd outlives slurmd by design) and their
#    processes: job processes first (TERM, then KILL), then slurmstepd itself.
STEPDS=$(stepds)
LEFT=""
for ps in $JOBPIDS; do
    pid=${ps%%:*}
    if alive "$pid" && [ "$(starttime "$pid")" = "${ps#*:}" ]; then LEFT="$LEFT $pid"; fi
done
if [ -n "$STEPDS$LEFT" ]; then
    DESC=$(descendants $STEPDS)
    for pid in $(printf '%s\n' $LEFT $DESC | sort -un); do
        kill_pid "$pid" "job process" || rc=1
    done
    for pid in $STEPDS; do
        GRACE=3 kill_pid "$pid" slurmstepd || rc=1
    done
fi

if [ -n "$MUNGED" ]; then
    if ours "$MUNGED" munged; then kill_pid "$MUNGED" munged || rc=1
    elif alive "$MUNGED"; then log "pid $MUNGED in munged.pid is not this cluster's munged; left alone"; fi
fi

# Drop pid files whose process is gone (keep any whose pid is still alive).
for f in slurmctld slurmd munged; do
    p=$(pid_of "$RUN/$f.pid" || true)
    if [ -z "$p" ] || ! alive "$p"; then rm -f "$RUN/$f.pid"; fi
done
[ $rc -eq 0 ] && log "stopped cluster in $BASE" || log "cluster in $BASE: some processes could not be stopped"
exit $rc
