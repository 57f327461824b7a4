# shellcheck shell=bash
# A private one-node Slurm for tests, sourced by run_slurm_test.sh:
#   slurm_up DIR     munged, slurmctld and slurmd with everything in DIR (key,
#                    sockets, slurm.conf, state, logs, pid files) on free ports;
#                    exports SLURM_CONF; returns 77 (skip) where it cannot start
#   slurm_down DIR   cancels the jobs, stops the three daemons by their pid
#                    files (SIGKILL after 10 s) and leaves DIR to the caller
#   slurm_sweep PREFIX  the same for folders PREFIX* older than 10 minutes,
#                    which a killed run left, and removes them
# It touches nothing outside DIR: no /etc/munge, no /etc/slurm, no system
# daemon, so it runs beside a real Slurm or another copy of itself.

slurm_note() { echo "slurm_cluster: $*" >&2; }

# Free TCP ports on this machine, one per line.
slurm_free_ports() {
  /usr/bin/python3 - "$1" <<'EOF'
import socket, sys
socks = [socket.socket() for _ in range(int(sys.argv[1]))]
for s in socks:
    s.bind(("127.0.0.1", 0))
print("\n".join(str(s.getsockname()[1]) for s in socks))
EOF
}

# Waits up to $2 seconds for the command $1 (a string) to succeed.
slurm_wait_for() {
  local until=$((SECONDS + $2))
  while ! eval "$1" >/dev/null 2>&1; do
    [ $SECONDS -lt $until ] || return 1
    sleep 0.2
  done
}

slurm_up() {
  local dir="$1" host cpus mem_mb ports ctld_port d_port
  if [ "$(id -u)" -ne 0 ]; then
    slurm_note "needs root (it starts munged and slurmd)"
    return 77
  fi
  local tool
  for tool in mungekey munged slurmctld slurmd sbatch sinfo squeue scontrol scancel; do
    if ! command -v "$tool" >/dev/null; then
      slurm_note "no $tool: install slurm-wlm and munge (scripts/install_deps.sh)"
      return 77
    fi
  done
  if ! id munge >/dev/null 2>&1; then
    slurm_note "no munge user (the munge package makes it)"
    return 77
  fi
  host="$(hostname -s)"
  cpus="$(nproc)"
  # Below the machine's memory, so slurmd does not drain the node for it.
  mem_mb=$(($(sed -n 's/^MemTotal: *\([0-9]*\) kB/\1/p' /proc/meminfo) * 9 / 10240))
  mkdir -p "$dir"/{munge,state,spool,log}
  chmod 0755 "$dir"  # the munge user reaches its folder through it
  chown munge:munge "$dir/munge"
  chmod 0700 "$dir/munge"
  mungekey -c -k "$dir/munge/munge.key" 2>"$dir/log/mungekey.log" || {
    slurm_note "mungekey -c failed: $(cat "$dir/log/mungekey.log")"
    return 77
  }
  chown munge:munge "$dir/munge/munge.key"
  # --force: the folder is under /tmp, whose sticky bit munged would refuse.
  if ! runuser -u munge -- munged --force --socket="$dir/munge/socket" \
    --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" \
    2>"$dir/log/munged.err"; then
    slurm_note "munged did not start: $(cat "$dir/log/munged.err")"
    return 77
  fi
  mapfile -t ports < <(slurm_free_ports 2)
  ctld_port="${ports[0]}" d_port="${ports[1]}"
  cat >"$dir/slurm.conf" <<EOF
ClusterName=jointkintest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=2
MinJobAge=600
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  # -i: ignore state a crashed earlier copy might have left (there is none: a new DIR).
  slurmctld -i -f "$SLURM_CONF" 2>"$dir/log/slurmctld.err" || {
    slurm_note "slurmctld did not start: $(cat "$dir/log/slurmctld.err")"
    return 77
  }
  slurmd -f "$SLURM_CONF" 2>"$dir/log/slurmd.err" || {
    slurm_note "slurmd did not start: $(cat "$dir/log/slurmd.err")"
    return 77
  }
  if ! slurm_wait_for "sinfo -h -N -o %t | grep -qx idle" 30; then
    slurm_note "the node did not come up idle in 30 s: $(sinfo -N 2>&1 | tail -n 1)"
    tail -n 5 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 2>/dev/null
    return 77
  fi
}

# Stops the daemon $2 whose pid is in file $1, waiting for it to go; a pid
# that is now another program's is left alone.
slurm_stop_pidfile() {
  local file="$1" name="$2" pid
  [ -s "$file" ] || return 0
  pid="$(cat "$file")"
  [ "$(ps -p "$pid" -o comm= 2>/dev/null)" = "$name" ] || return 0
  kill -TERM "$pid" 2>/dev/null || return 0
  slurm_wait_for "! kill -0 $pid" 10 || kill -KILL "$pid" 2>/dev/null
  slurm_wait_for "! kill -0 $pid" 5 || slurm_note "pid $pid from $file does not stop"
}

slurm_down() {
  local dir="$1"
  if [ -s "$dir/slurmctld.pid" ] && [ -n "${SLURM_CONF:-}" ]; then
    scancel --full --quiet --partition=test 2>/dev/null
    slurm_wait_for "[ -z \"\$(squeue -h -t running,completing -o %i)\" ]" 15 ||
      slurm_note "jobs still running at shutdown: $(squeue -h 2>&1 | tr '\n' ' ')"
  fi
  slurm_stop_pidfile "$dir/slurmd.pid" slurmd
  slurm_stop_pidfile "$dir/slurmctld.pid" slurmctld
  slurm_stop_pidfile "$dir/munge/munged.pid" munged
}

# Stops the daemons of clusters DIR-PREFIX* older than 10 minutes (a run
# killed before its trap, e.g. by a ctest timeout) and removes their folders.
# A younger one may be another run's, which is left alone.
slurm_sweep() {
  local prefix="$1" dir
  while IFS= read -r dir; do
    slurm_note "stopping the daemons of a stale test cluster in $dir"
    (SLURM_CONF="$dir/slurm.conf" slurm_down "$dir")
    rm -rf "$dir"
  done < <(find "$(dirname "$prefix")" -maxdepth 1 -name "$(basename "$prefix")*" -mmin +10 2>/dev/null)
}
