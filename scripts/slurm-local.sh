#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the tests of `validate --slurm` (docs/md-engine.md, "Sharded
# runs and Slurm").
#
#   scripts/slurm-local.sh install   # apt-get install slurm-wlm munge (Debian's packages; needs root)
#   scripts/slurm-local.sh start     # write slurm.conf, start munged, slurmctld, slurmd; wait for an idle node
#   scripts/slurm-local.sh status    # sinfo and squeue
#   scripts/slurm-local.sh stop      # stop the three daemons (only those this script started)
#
# The node is named by `hostname -s` and has the CPUs of `nproc`; it runs as root (SlurmUser=root) with
# proctrack/linuxproc, task/none and select/cons_tres with CR_CPU, the settings known to work in containers
# without cgroups or systemd. State and logs go to $SLURM_LOCAL_DIR (default /var/lib/grancasimir-slurm).
# Exit codes: 0 done, 1 failure, 3 the packages cannot be installed (callers skip on 3).
set -euo pipefail

STATE=${SLURM_LOCAL_DIR:-/var/lib/grancasimir-slurm}
CONF_DIR=/etc/slurm
NODE=$(hostname -s)
CPUS=$(nproc)

log() { echo "slurm-local: $*" >&2; }

have_slurm() { command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; }

install() {
    if have_slurm; then
        log "slurm-wlm and munge are installed"
        return 0
    fi
    if [ "$(id -u)" != 0 ]; then
        log "installing needs root"
        return 3
    fi
    export DEBIAN_FRONTEND=noninteractive
    if ! apt-get update -qq >&2 || ! apt-get install -y -qq --no-install-recommends slurm-wlm munge >&2; then
        log "apt-get could not install slurm-wlm and munge"
        return 3
    fi
    have_slurm || { log "installed, but slurmctld/slurmd/munged are not on PATH"; return 3; }
    log "installed $(slurmctld -V 2>/dev/null || echo slurm)"
}

write_conf() {
    mkdir -p "$CONF_DIR" "$STATE/ctld" "$STATE/d" "$STATE/log"
    # The node's memory in MB (slurmd refuses a node that claims more than it has).
    local mem
    mem=$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)
    cat >"$CONF_DIR/slurm.conf" <<EOF
# Written by scripts/slurm-local.sh: a one-node cluster for tests.
ClusterName=grancasimir-local
SlurmctldHost=$NODE
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName=$NODE CPUs=$CPUS RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
    # Debian's slurmd also reads cgroup.conf if present; none is needed with proctrack/linuxproc.
    log "wrote $CONF_DIR/slurm.conf (node $NODE, $CPUS CPUs, ${mem} MB)"
}

start_munge() {
    if pgrep -x munged >/dev/null; then
        log "munged already runs"
        return
    fi
    if [ ! -s /etc/munge/munge.key ]; then
        mkdir -p /etc/munge
        if command -v mungekey >/dev/null; then
            mungekey --create --keyfile=/etc/munge/munge.key --force
        else
            dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
        fi
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    chmod 755 /run/munge
    runuser -u munge -- /usr/sbin/munged
    log "started munged"
}

start() {
    have_slurm || { log "not installed (run: $0 install)"; return 3; }
    write_conf
    start_munge
    if ! pgrep -x slurmctld >/dev/null; then
        slurmctld
        log "started slurmctld"
    fi
    if ! pgrep -x slurmd >/dev/null; then
        slurmd
        log "started slurmd"
    fi
    local i
    for i in $(seq 1 60); do
        if sinfo -h -N -o '%T' 2>/dev/null | grep -qx idle; then
            log "node $NODE idle after ${i} s"
            sinfo
            return 0
        fi
        # A node that was down (an earlier, stopped cluster) comes back with an explicit resume.
        if [ "$i" = 10 ]; then
            scontrol update NodeName="$NODE" State=RESUME 2>/dev/null || true
        fi
        sleep 1
    done
    log "the node did not become idle within 60 s:"
    sinfo -N -l >&2 || true
    tail -n 20 "$STATE/log/slurmctld.log" "$STATE/log/slurmd.log" >&2 || true
    return 1
}

stop_one() {
    local name=$1 pidfile=$2 pid
    if [ -s "$pidfile" ]; then
        pid=$(cat "$pidfile")
        if kill -0 "$pid" 2>/dev/null; then
            kill "$pid"
            # Wait (up to 15 s) until it has shut down, so that a start right after finds no daemon.
            local i
            for i in $(seq 1 30); do
                kill -0 "$pid" 2>/dev/null || break
                sleep 0.5
            done
            log "stopped $name (pid $pid)"
        fi
        rm -f "$pidfile"
    fi
}

stop() {
    stop_one slurmd "$STATE/slurmd.pid"
    stop_one slurmctld "$STATE/slurmctld.pid"
    stop_one munged /run/munge/munged.pid
}

status() {
    sinfo
    squeue
}

case "${1:-}" in
install) install ;;
start) start ;;
stop) stop ;;
status) status ;;
*)
    echo "usage: $0 {install|start|stop|status}" >&2
    exit 2
    ;;
esac
