#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying `harness sweep --slurm` and for the
# tests. Everything lives in one state directory of its own; nothing under /etc is changed.
#
#   scripts/local-slurm.sh up       # install when missing, start, wait for an idle node,
#                                   # print SLURM_CONF=... on stdout (export it)
#   scripts/local-slurm.sh status   # the daemons of this state directory and the node
#   scripts/local-slurm.sh down     # cancel the jobs, stop the daemons it started, remove it
#
# Environment:
#   LOCAL_SLURM_DIR         the state directory (default /tmp/local-slurm-$UID); its parent
#                           must not be group- or world-writable unless it has the sticky bit
#                           (munged refuses such a path), /tmp is fine
#   LOCAL_SLURM_CTLD_PORT   slurmctld's port (default: a free one)
#   LOCAL_SLURM_SLURMD_PORT slurmd's port (default: a free one)
#
# Installs Debian's `slurm-wlm` and `munge` with apt-get when slurmctld, slurmd, sbatch or
# munged is missing (needs root). Daemons run as the calling user (root in CI).
#
# What the machines taught us: munged wants its socket directory o+x; clients without
# SLURM_CONF look the controller up by DNS SRV and fail; slurmctld forks before it binds its
# port, so success is judged by its pid and its log, not its exit code;
# SchedulerParameters=batch_sched_delay=0 makes a submitted array start at once.
set -euo pipefail

STATE="${LOCAL_SLURM_DIR:-/tmp/local-slurm-$(id -u)}"
CONF="$STATE/slurm.conf"
MARK="LOCAL_SLURM_STATE=$STATE"

say() { echo "local-slurm: $*" >&2; }
die() {
    say "$*"
    exit 1
}

install_missing() {
    local missing=0
    for tool in slurmctld slurmd sbatch squeue sinfo scancel munged mungekey; do
        PATH="$PATH:/usr/sbin:/sbin" command -v "$tool" >/dev/null 2>&1 || missing=1
    done
    [ "$missing" = 0 ] && return 0
    [ "$(id -u)" = 0 ] || die "slurm-wlm and munge are missing; install them (apt-get install slurm-wlm munge) or run this as root"
    say "installing slurm-wlm and munge (Debian packages)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >&2 || die "apt-get update failed"
    # policy-rc.d keeps the packages' own service scripts from starting daemons on the system
    # paths: we start our own.
    local policy=/usr/sbin/policy-rc.d created_policy=0
    if [ ! -e "$policy" ]; then
        printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod +x "$policy" && created_policy=1
    fi
    local rc=0
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >&2 || rc=$?
    [ "$created_policy" = 1 ] && rm -f "$policy"
    [ "$rc" = 0 ] || die "apt-get install slurm-wlm munge failed"
}

# A TCP port nobody listens on.
free_port() {
    local port
    for _ in $(seq 1 200); do
        port=$((20000 + RANDOM % 30000))
        if ! ss -Htln 2>/dev/null | awk '{print $4}' | grep -q ":$port\$"; then
            if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
                echo "$port"
                return 0
            fi
        fi
    done
    die "no free TCP port found"
}

# The pid in pid file $1 if that process is alive and is daemon $2.
live_pid() {
    local file="$1" name="$2" pid
    [ -s "$file" ] || return 1
    pid="$(tr -dc '0-9' <"$file")"
    [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] || return 1
    tr '\0' ' ' <"/proc/$pid/cmdline" | grep -q "$name" || return 1
    echo "$pid"
}

# Wait until pid file $1 names a live $2, at most $3 seconds.
wait_daemon() {
    local file="$1" name="$2" seconds="$3" log="$4"
    for _ in $(seq 1 $((seconds * 10))); do
        live_pid "$file" "$name" >/dev/null && return 0
        sleep 0.1
    done
    say "$name did not start; the end of its log $log:"
    tail -n 20 "$log" >&2 2>/dev/null || true
    return 1
}

write_conf() {
    local ctld_port="${LOCAL_SLURM_CTLD_PORT:-$(free_port)}"
    local slurmd_port="${LOCAL_SLURM_SLURMD_PORT:-$(free_port)}"
    while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port="$(free_port)"; done
    # `slurmd -C` prints this machine's NodeName=... CPUs=... RealMemory=... line.
    local node
    node="$(PATH="$PATH:/usr/sbin" slurmd -C | grep '^NodeName=' | head -n 1)" ||
        die "slurmd -C printed no node line"
    node="$(sed -E 's/^NodeName=[^ ]+/NodeName=localhost NodeAddr=127.0.0.1/' <<<"$node")"
    local user
    user="$(id -un)"
    cat >"$CONF" <<EOF
# Written by scripts/local-slurm.sh: a one-node cluster on localhost.
ClusterName=local
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$STATE/munge/munge.socket
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/slurmd
SlurmctldPidFile=$STATE/run/slurmctld.pid
SlurmdPidFile=$STATE/run/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
$node State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
}

up() {
    install_missing
    export PATH="$PATH:/usr/sbin:/sbin"
    if live_pid "$STATE/run/slurmctld.pid" slurmctld >/dev/null 2>&1; then
        say "already up in $STATE"
        echo "SLURM_CONF=$CONF"
        return 0
    fi
    rm -rf "$STATE"
    mkdir -p "$STATE"/{munge,log,run,ctld,slurmd}
    # munged checks the whole path: the socket directory needs o+x, and no directory on it
    # may be group- or world-writable without the sticky bit.
    chmod 755 "$STATE" "$STATE"/{munge,log,run,ctld,slurmd}
    chmod 700 "$STATE/munge"
    chmod 711 "$STATE/munge"
    mungekey --create --keyfile="$STATE/munge/munge.key" --bits=1024 2>/dev/null ||
        { dd if=/dev/urandom of="$STATE/munge/munge.key" bs=128 count=1 status=none; }
    chmod 600 "$STATE/munge/munge.key"
    write_conf

    say "starting munged, slurmctld and slurmd in $STATE"
    env "$MARK" munged --force \
        --socket="$STATE/munge/munge.socket" \
        --key-file="$STATE/munge/munge.key" \
        --log-file="$STATE/log/munged.log" \
        --pid-file="$STATE/run/munged.pid" \
        --seed-file="$STATE/munge/munged.seed" >>"$STATE/log/munged.log" 2>&1 ||
        { say "munged failed:"; tail -n 20 "$STATE/log/munged.log" >&2; exit 1; }
    wait_daemon "$STATE/run/munged.pid" munged 10 "$STATE/log/munged.log" || exit 1

    export SLURM_CONF="$CONF"
    # slurmctld forks before binding its port: its exit status says little; the pid file and
    # the log do.
    env "$MARK" slurmctld -f "$CONF" >>"$STATE/log/slurmctld.log" 2>&1 || true
    wait_daemon "$STATE/run/slurmctld.pid" slurmctld 15 "$STATE/log/slurmctld.log" || exit 1
    local ok=0
    for _ in $(seq 1 100); do
        if scontrol ping 2>/dev/null | grep -q 'is UP'; then
            ok=1
            break
        fi
        live_pid "$STATE/run/slurmctld.pid" slurmctld >/dev/null || break
        sleep 0.1
    done
    if [ "$ok" != 1 ]; then
        say "slurmctld does not answer; the end of its log:"
        tail -n 20 "$STATE/log/slurmctld.log" >&2 || true
        exit 1
    fi
    env "$MARK" slurmd -f "$CONF" -N localhost >>"$STATE/log/slurmd.log" 2>&1 || true
    wait_daemon "$STATE/run/slurmd.pid" slurmd 15 "$STATE/log/slurmd.log" || exit 1

    local state=""
    for _ in $(seq 1 300); do
        state="$(sinfo -h -N -n localhost -o %T 2>/dev/null | head -n 1)"
        [ "$state" = idle ] && break
        sleep 0.1
    done
    if [ "$state" != idle ]; then
        say "the node is '${state:-unknown}', not idle, after 30 s; the end of the logs:"
        tail -n 10 "$STATE/log/slurmctld.log" "$STATE/log/slurmd.log" >&2 || true
        exit 1
    fi
    say "up: node localhost idle ($(grep -o 'CPUs=[0-9]*' "$CONF"))"
    echo "SLURM_CONF=$CONF"
}

status() {
    export PATH="$PATH:/usr/sbin:/sbin"
    local any=0
    for d in munged slurmctld slurmd; do
        if pid="$(live_pid "$STATE/run/$d.pid" "$d")"; then
            echo "$d: running, pid $pid"
            any=1
        else
            echo "$d: not running"
        fi
    done
    if [ "$any" = 1 ] && [ -f "$CONF" ]; then
        echo "SLURM_CONF=$CONF"
        SLURM_CONF="$CONF" sinfo -N -o '%N %T %C' 2>&1 || true
        return 0
    fi
    return 1
}

# Processes started from our daemons (job steps) carry the marker in their environment.
marked_pids() {
    local f pid
    for f in /proc/[0-9]*/environ; do
        pid="${f#/proc/}"
        pid="${pid%/environ}"
        [ "$pid" = "$$" ] && continue
        if { tr "\\0" "\\n" <"$f"; } 2>/dev/null | grep -qxF "$MARK"; then
            echo "$pid"
        fi
    done
}

stop_pid() {
    local pid="$1"
    kill -TERM "$pid" 2>/dev/null || return 0
    for _ in $(seq 1 100); do
        [ -d "/proc/$pid" ] || return 0
        sleep 0.1
    done
    kill -KILL "$pid" 2>/dev/null || true
}

down() {
    export PATH="$PATH:/usr/sbin:/sbin"
    if [ ! -d "$STATE" ]; then
        say "nothing to stop: $STATE does not exist"
        return 0
    fi
    if live_pid "$STATE/run/slurmctld.pid" slurmctld >/dev/null; then
        # Cancel what is queued or running, so no job step outlives slurmd.
        SLURM_CONF="$CONF" scancel --full --quiet --user="$(id -un)" 2>/dev/null || true
        for _ in $(seq 1 100); do
            [ -z "$(SLURM_CONF="$CONF" squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.1
        done
    fi
    for d in slurmd slurmctld munged; do
        if pid="$(live_pid "$STATE/run/$d.pid" "$d")"; then
            stop_pid "$pid"
        fi
    done
    for pid in $(marked_pids); do
        stop_pid "$pid"
    done
    rm -rf "$STATE"
    say "down: stopped the daemons of $STATE and removed it"
}

case "${1:-}" in
up) up ;;
down) down ;;
status) status ;;
*)
    echo "usage: $0 up|down|status   (state in \$LOCAL_SLURM_DIR, default /tmp/local-slurm-\$UID)" >&2
    exit 2
    ;;
esac
