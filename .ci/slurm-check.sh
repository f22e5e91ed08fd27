#!/usr/bin/env bash
# Proof of the cluster path on a live Slurm: start a single-node cluster on localhost (munged,
# slurmctld, slurmd; no accounting database), run the test config through Snakemake's Slurm
# executor with profiles/slurm, run the same config locally, and check that the outputs agree
# (tests/slurm/slurm_compare.py). Both runs use one frozen copy of the code (a clone of the
# repository at HEAD, plus the working tree's changes unless GRANET_SLURM_SOURCE=HEAD), so edits
# made meanwhile cannot make them differ. Every daemon started here is stopped by its PID on
# exit, also on failure or interruption. Last line: "slurm-check: PASS ..." or "slurm-check: FAIL: ...".
#
# Needs root when Slurm or munge must be installed (Debian: apt-get install slurm-wlm munge
# slurm-client) and to start slurmd. Creates .venv-slurm (pip install -e '.[slurm]') if missing.
#
# Environment (all optional):
#   GRANET_SLURM_SOURCE       worktree (default: HEAD plus uncommitted changes) or HEAD
#   GRANET_SLURM_SNAKEFILE    workflow to run          (default: <copy>/Snakefile)
#   GRANET_SLURM_CONFIGFILE   its config               (default: <copy>/config/test.yaml)
#   GRANET_SLURM_DATASET      dataset to compare, relative to the run directory
#                             (default: results/test/dataset.nc, where config/test.yaml writes)
#   GRANET_SLURM_VENV         environment with the plugin (default: <repo>/.venv-slurm)
#   GRANET_SLURM_RUN_TIMEOUT  seconds allowed for each of the two runs (default: 900)
#   GRANET_SLURM_KEEP=1       keep the temporary directory (configs, logs, both runs)
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SOURCE_MODE="${GRANET_SLURM_SOURCE:-worktree}"
DATASET="${GRANET_SLURM_DATASET:-results/test/dataset.nc}"
VENV_SLURM="${GRANET_SLURM_VENV:-$REPO/.venv-slurm}"
RUN_TIMEOUT="${GRANET_SLURM_RUN_TIMEOUT:-900}"
START_SECONDS=$SECONDS

WORK=""
MUNGED_PID=""
SLURMCTLD_PID=""
SLURMD_PID=""
RUN_PID=""
POLICY_RC_CREATED=""
RUN_SLURM_CREATED=""
FAIL_REASON="interrupted or failed before the end"
PASSED=""

log() { printf '[slurm-check %4ds] %s\n' "$((SECONDS - START_SECONDS))" "$*"; }
fail() {
    FAIL_REASON="$*"
    exit 1
}

# Stop one daemon by its PID: TERM, up to 15 s grace, then KILL.
stop_pid() {
    local name="$1" pid="$2" waited=0
    [ -n "$pid" ] || return 0
    if kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid" 2>/dev/null || true
        while kill -0 "$pid" 2>/dev/null && [ "$waited" -lt 150 ]; do
            sleep 0.1
            waited=$((waited + 1))
        done
        if kill -0 "$pid" 2>/dev/null; then
            log "$name (pid $pid) ignored TERM: KILL"
            kill -KILL "$pid" 2>/dev/null || true
        fi
        wait "$pid" 2>/dev/null || true
        log "stopped $name (pid $pid)"
    fi
}

# Stop a workflow run: `timeout` leads its own process group (its PID is the group's ID), so
# TERM to the group reaches Snakemake, which cancels its Slurm jobs; KILL after 15 s.
stop_run_group() {
    local pid="$1" waited=0
    kill -0 -- "-$pid" 2>/dev/null || return 0
    kill -TERM -- "-$pid" 2>/dev/null || true
    while kill -0 -- "-$pid" 2>/dev/null && [ "$waited" -lt 150 ]; do
        sleep 0.1
        waited=$((waited + 1))
    done
    kill -KILL -- "-$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    log "stopped the workflow run (process group $pid)"
}

show_logs() {
    [ -n "$WORK" ] && [ -d "$WORK" ] || return 0
    local file
    for file in "$WORK"/log/*.log "$WORK"/slurm-run.log "$WORK"/local-run.log; do
        [ -s "$file" ] || continue
        echo "----- last lines of $file"
        tail -n 25 "$file"
    done
    find "$WORK/run-slurm/.snakemake/slurm_logs" -name '*.log' 2>/dev/null | head -n 3 |
        while read -r file; do
            echo "----- last lines of $file"
            tail -n 15 "$file"
        done
}

cleanup() {
    local status=$?
    set +e
    trap - EXIT INT TERM
    [ -z "$PASSED" ] && [ "$status" -eq 0 ] && status=1
    if [ -n "$RUN_PID" ]; then
        stop_run_group "$RUN_PID"
    fi
    # Jobs still known to our controller: cancel them so that no job step outlives slurmd.
    if [ -n "$SLURMCTLD_PID" ] && kill -0 "$SLURMCTLD_PID" 2>/dev/null; then
        local jobs
        jobs="$(timeout 10 squeue -h -t PENDING,RUNNING,CONFIGURING,COMPLETING -o %i 2>/dev/null)"
        if [ -n "$jobs" ]; then
            log "cancelling leftover jobs: $(echo "$jobs" | tr '\n' ' ')"
            # shellcheck disable=SC2086
            timeout 10 scancel $jobs
            sleep 2
        fi
    fi
    stop_pid "slurmd" "$SLURMD_PID"
    stop_pid "slurmctld" "$SLURMCTLD_PID"
    stop_pid "munged" "$MUNGED_PID"
    if [ -n "$POLICY_RC_CREATED" ]; then
        rm -f /usr/sbin/policy-rc.d
    fi
    # the link to our temporary config, for the srun inside jobs
    if [ -n "$WORK" ] && [ -L /run/slurm/conf ] && [[ "$(readlink /run/slurm/conf)" == "$WORK"/* ]]; then
        rm -f /run/slurm/conf
        [ -n "$RUN_SLURM_CREATED" ] && rmdir /run/slurm 2>/dev/null
    fi
    if [ "$status" -ne 0 ]; then
        show_logs
    fi
    if [ -n "$WORK" ] && [ -d "$WORK" ]; then
        if [ "${GRANET_SLURM_KEEP:-0}" = "1" ]; then
            log "kept $WORK"
        else
            rm -rf "$WORK"
        fi
    fi
    local total=$((SECONDS - START_SECONDS))
    if [ "$status" -eq 0 ]; then
        echo "slurm-check: PASS (cluster run equals local run; ${total} s in all)"
    else
        echo "slurm-check: FAIL: ${FAIL_REASON} (${total} s)"
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'FAIL_REASON="interrupted"; exit 130' INT TERM

# ---------------------------------------------------------------- 1. software
case "$SOURCE_MODE" in worktree | HEAD) ;; *) fail "GRANET_SLURM_SOURCE must be worktree or HEAD, not '$SOURCE_MODE'" ;; esac

missing=""
for tool in munged mungekey slurmctld slurmd sbatch squeue scancel sinfo scontrol; do
    command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
done
if [ -n "$missing" ]; then
    [ "$(id -u)" -eq 0 ] || fail "missing$missing; installing slurm-wlm and munge needs root"
    command -v apt-get >/dev/null || fail "missing$missing and no apt-get to install them"
    log "installing slurm-wlm, slurm-client and munge (missing:$missing)"
    # Keep the packages' init scripts from starting system daemons: this script starts its own.
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
        chmod 755 /usr/sbin/policy-rc.d
        POLICY_RC_CREATED=1
    fi
    apt-get update -q >/dev/null 2>&1 || fail "apt-get update failed"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
        slurm-wlm slurm-client munge >/dev/null 2>&1 || fail "apt-get install slurm-wlm munge failed"
    if [ -n "$POLICY_RC_CREATED" ]; then
        rm -f /usr/sbin/policy-rc.d
        POLICY_RC_CREATED=""
    fi
    log "installed"
fi
[ "$(id -u)" -eq 0 ] || fail "slurmd must run as root here (it starts jobs as their user)"
# The executor's job step drops SLURM_CONF from the job's environment, so the srun inside each
# job reads /etc/slurm/slurm.conf, else /run/slurm/conf/slurm.conf (where a configless slurmd
# publishes its config). We publish ours there, the same way, and remove the link at exit.
[ ! -e /etc/slurm/slurm.conf ] || fail "/etc/slurm/slurm.conf exists: use a machine without a Slurm configuration"
[ ! -e /run/slurm/conf ] || fail "/run/slurm/conf exists: another slurmd runs here"
[ -d /run/slurm ] || RUN_SLURM_CREATED=1

if ! "$VENV_SLURM/bin/python" -c "import snakemake_executor_plugin_slurm" 2>/dev/null; then
    log "creating $VENV_SLURM with the slurm extra"
    pip_log="$(mktemp "${TMPDIR:-/tmp}/granet-slurm-pip.XXXXXX")"
    if ! { python3 -m venv "$VENV_SLURM" && "$VENV_SLURM/bin/pip" install -q -e "$REPO[slurm]"; } \
        >"$pip_log" 2>&1; then
        tail -n 20 "$pip_log"
        rm -f "$pip_log"
        fail "could not create $VENV_SLURM with pip install -e '.[slurm]'"
    fi
    rm -f "$pip_log"
    log "created $VENV_SLURM"
fi
LOCAL_SNAKEMAKE="$REPO/.venv/bin/snakemake"
[ -x "$LOCAL_SNAKEMAKE" ] || LOCAL_SNAKEMAKE="$VENV_SLURM/bin/snakemake"
COMPARE_PYTHON="$REPO/.venv/bin/python"
[ -x "$COMPARE_PYTHON" ] || COMPARE_PYTHON="$VENV_SLURM/bin/python"

# ---------------------------------------------------------------- 2. frozen copy of the code
WORK="$(mktemp -d "${TMPDIR:-/tmp}/granet-slurm.XXXXXX")"
SOURCE="$WORK/source"
if COMMIT="$(git -C "$REPO" rev-parse HEAD 2>/dev/null)"; then
    git clone -q --no-checkout "$REPO" "$SOURCE" && git -C "$SOURCE" checkout -q --detach "$COMMIT" ||
        fail "could not clone $REPO at $COMMIT"
    if [ "$SOURCE_MODE" = worktree ]; then
        # tracked and new (not ignored) files as they are now; files deleted here deleted there
        (cd "$REPO" && git ls-files -z --cached --others --exclude-standard |
            tar --null --ignore-failed-read -T - -cf - 2>/dev/null) | tar -C "$SOURCE" -xpf - ||
            fail "could not copy the working tree"
        (cd "$REPO" && git ls-files -z --deleted) | (cd "$SOURCE" && xargs -0 -r rm -f)
    fi
else
    [ "$SOURCE_MODE" = worktree ] || fail "GRANET_SLURM_SOURCE=HEAD needs a git repository"
    mkdir -p "$SOURCE"
    (cd "$REPO" && tar --exclude='.venv*' --exclude=./results --exclude=.snakemake -cf - .) |
        tar -C "$SOURCE" -xpf - || fail "could not copy $REPO"
fi
# numba's compiled kernels: reused where the source's mtime and size are unchanged
(cd "$REPO" && find src -path '*/__pycache__/*' \( -name '*.nbi' -o -name '*.nbc' \) -print0 |
    tar --null -T - -cf - 2>/dev/null) | tar -C "$SOURCE" -xpf - 2>/dev/null || true
# granet is imported from the copy in both runs (and in every Slurm job: sbatch --export=ALL)
export PYTHONPATH="$SOURCE/src${PYTHONPATH:+:$PYTHONPATH}"
SNAKEFILE="${GRANET_SLURM_SNAKEFILE:-$SOURCE/Snakefile}"
CONFIGFILE="${GRANET_SLURM_CONFIGFILE:-$SOURCE/config/test.yaml}"
PROFILE="$SOURCE/profiles/slurm"
[ -f "$SNAKEFILE" ] || fail "no workflow at $SNAKEFILE"
[ -f "$CONFIGFILE" ] || fail "no config at $CONFIGFILE"
[ -f "$PROFILE/config.yaml" ] || fail "no profile at $PROFILE/config.yaml"
log "code: $SOURCE_MODE of $REPO at ${COMMIT:-(no git)}, copied to $SOURCE"

# ---------------------------------------------------------------- 3. configuration
chmod 755 "$WORK" # munged runs as user munge and must reach its own directory
mkdir -p "$WORK"/{etc,state,spool,run,log,munge,munge-socket}
chown munge:munge "$WORK/munge" "$WORK/munge-socket"
chmod 700 "$WORK/munge"
chmod 755 "$WORK/munge-socket" # munged wants its socket directory searchable by all
mungekey --create --keyfile="$WORK/munge/munge.key" >/dev/null 2>&1 ||
    dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chown munge:munge "$WORK/munge/munge.key"
chmod 400 "$WORK/munge/munge.key"
MUNGE_SOCKET="$WORK/munge-socket/munge.socket"

# Two free TCP ports, so a system Slurm on the default ports is left alone.
read -r CTLD_PORT SLURMD_PORT < <("$COMPARE_PYTHON" - <<'EOF'
import socket
sockets = [socket.socket() for _ in range(2)]
for s in sockets:
    s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in sockets))
EOF
)
NODE="$(hostname -s)"
CPUS="$(nproc)"
# RealMemory a little below the machine's, so slurmd does not drain the node as too small.
MEMORY_MB=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 * 9 / 10))

export SLURM_CONF="$WORK/etc/slurm.conf"
cat >"$SLURM_CONF" <<EOF
# single-node test cluster written by .ci/slurm-check.sh
ClusterName=granet-check
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=1000
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
ReturnToService=2
# finished jobs stay visible to squeue, which is how the executor learns their state
MinJobAge=600
InactiveLimit=0
KillWait=5
SlurmdTimeout=60
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEMORY_MB State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
# 22.05 refuses CgroupPlugin=disabled; v1 without automount is accepted and never used here.
cat >"$WORK/etc/cgroup.conf" <<EOF
CgroupPlugin=cgroup/v1
CgroupAutomount=no
EOF
mkdir -p /run/slurm
ln -s "$WORK/etc" /run/slurm/conf

# ---------------------------------------------------------------- 4. daemons
log "starting munged, slurmctld, slurmd (ports $CTLD_PORT/$SLURMD_PORT, $CPUS CPUs, $MEMORY_MB MB)"
setpriv --reuid=munge --regid=munge --init-groups \
    munged --foreground --socket="$MUNGE_SOCKET" --key-file="$WORK/munge/munge.key" \
    --pid-file="$WORK/munge/munged.pid" --seed-file="$WORK/munge/munged.seed" \
    --log-file="$WORK/munge/munged.log" >"$WORK/log/munged.out" 2>&1 &
MUNGED_PID=$!
for _ in $(seq 100); do
    [ -S "$MUNGE_SOCKET" ] && break
    kill -0 "$MUNGED_PID" 2>/dev/null || break
    sleep 0.1
done
[ -S "$MUNGE_SOCKET" ] || fail "munged did not start: $(cat "$WORK/log/munged.out" "$WORK/munge/munged.log" 2>/dev/null | tail -n 3)"

slurmctld -D -c -f "$SLURM_CONF" >"$WORK/log/slurmctld.out" 2>&1 &
SLURMCTLD_PID=$!
slurmd -D -f "$SLURM_CONF" -N "$NODE" >"$WORK/log/slurmd.out" 2>&1 &
SLURMD_PID=$!

node_state=""
for _ in $(seq 60); do
    kill -0 "$SLURMCTLD_PID" 2>/dev/null || fail "slurmctld exited: $(tail -n 3 "$WORK/log/slurmctld.out")"
    kill -0 "$SLURMD_PID" 2>/dev/null || fail "slurmd exited: $(tail -n 3 "$WORK/log/slurmd.out")"
    node_state="$(timeout 5 sinfo -h -N -n "$NODE" -o %T 2>/dev/null || true)"
    [ "$node_state" = "idle" ] && break
    sleep 1
done
[ "$node_state" = "idle" ] || fail "node $NODE not idle after 60 s (state: ${node_state:-none})"
log "cluster up: node $NODE idle"

# ---------------------------------------------------------------- 5. the two runs
run_workflow() { # name, log file, then the snakemake command
    local name="$1" logfile="$2"
    shift 2
    local started=$SECONDS
    timeout -k 10 "$RUN_TIMEOUT" "$@" >"$logfile" 2>&1 &
    RUN_PID=$!
    if ! wait "$RUN_PID"; then
        RUN_PID=""
        fail "the $name run failed (log: $logfile)"
    fi
    RUN_PID=""
    log "$name run done in $((SECONDS - started)) s"
}

# --cores caps what a group job asks for: a group of metric jobs sums their cores, and a
# request above the node's CPUs would stay PENDING (PartitionConfig) for ever.
log "cluster run: snakemake --profile profiles/slurm --cores $CPUS"
run_workflow "cluster" "$WORK/slurm-run.log" \
    "$VENV_SLURM/bin/snakemake" --profile "$PROFILE" --cores "$CPUS" --snakefile "$SNAKEFILE" \
    --configfile "$CONFIGFILE" --directory "$WORK/run-slurm"
submitted="$(grep -c 'Job .* has been submitted with SLURM jobid' "$WORK/slurm-run.log" || true)"
[ "$submitted" -gt 0 ] || fail "the cluster run submitted no Slurm job (log: $WORK/slurm-run.log)"
log "cluster run submitted $submitted Slurm job(s)"

log "local run: snakemake --cores $CPUS"
run_workflow "local" "$WORK/local-run.log" \
    "$LOCAL_SNAKEMAKE" --cores "$CPUS" --snakefile "$SNAKEFILE" \
    --configfile "$CONFIGFILE" --directory "$WORK/run-local"

# ---------------------------------------------------------------- 6. comparison
log "comparing outputs"
"$COMPARE_PYTHON" "$SOURCE/tests/slurm/slurm_compare.py" "$WORK/run-slurm" "$WORK/run-local" \
    --dataset "$DATASET" || fail "the cluster run and the local run differ"
PASSED=1
