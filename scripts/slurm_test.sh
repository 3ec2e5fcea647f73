#!/usr/bin/env bash
# The campaign on a real Slurm: installs Debian's slurmctld, slurmd, slurm-client and munge when
# missing, brings up a single-node cluster on localhost (state, spool, logs and pid files in a
# temporary directory), submits deploy/slurm/campaign.sbatch as a 4-task array of a small
# campaign, merges the shards and checks the merge is byte-identical to a local --jobs 2 run.
# Run from the repository root after the build (CI runs it from .ci/run); needs root.
#
#   bash scripts/slurm_test.sh [build/roost]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
roost="$(realpath "${1:-build/roost}")"
[ -x "$roost" ] || { echo "slurm_test: no roost binary at $roost (build first)"; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "slurm_test: needs root (daemons, munge)"; exit 2; }

pkgs=(slurmctld slurmd slurm-client munge)
missing=()
for p in "${pkgs[@]}"; do
  [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" = "install ok installed" ] || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "slurm_test: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
fi

work=$(mktemp -d /tmp/roost-slurm.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  [ -f "$work/slurmctld.pid" ] && kill "$(cat "$work/slurmctld.pid")" 2> /dev/null || true
  [ -f "$work/slurmd.pid" ] && kill "$(cat "$work/slurmd.pid")" 2> /dev/null || true
  [ -f "$work/munge/munged.pid" ] && kill "$(cat "$work/munge/munged.pid")" 2> /dev/null || true
  sleep 1
  rm -rf "$work"
}
trap cleanup EXIT

# munge: nothing creates its run directory here, and package scripts do not start services.
install -d -o munge -g munge -m 0755 /run/munge
[ -f /etc/munge/munge.key ] || mungekey --create > /dev/null 2>&1 || \
  { dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2> /dev/null; }
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
if ! munge -n 2> /dev/null | unmunge > /dev/null 2>&1; then
  # Its pid file in a directory munge may write (in the work directory, root's and mode 0700, it
  # was never written, so cleanup could not stop the daemon).
  chmod 0711 "$work"
  install -d -o munge -g munge "$work/munge"
  runuser -u munge -- munged --pid-file="$work/munge/munged.pid" --force
  for _ in $(seq 50); do munge -n 2> /dev/null | unmunge > /dev/null 2>&1 && break; sleep 0.1; done
fi
munge -n | unmunge > /dev/null || { echo "slurm_test: munge does not work"; exit 1; }

# Free ports for the controller and the node daemon.
port_free() { ! (exec 3<> "/dev/tcp/127.0.0.1/$1") 2> /dev/null; }
ctl_port=""
for p in $(seq 16817 2 16899); do
  if port_free "$p" && port_free $((p + 1)); then ctl_port=$p; break; fi
done
[ -n "$ctl_port" ] || { echo "slurm_test: no free ports"; exit 1; }
host=$(hostname -s)
node_line=$(slurmd -C | head -1 | sed -E "s/NodeName=[^ ]+/NodeName=$host/")
mkdir -p "$work/state" "$work/spool" "$work/logs"
cat > "$work/slurm.conf" <<CONF
ClusterName=roost
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$((ctl_port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldLogFile=$work/logs/slurmctld.log
SlurmdLogFile=$work/logs/slurmd.log
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=roost Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do [ -f "$work/slurmd.pid" ] && [ -f "$work/slurmctld.pid" ] && break; sleep 0.1; done
for _ in $(seq 100); do
  state=$(sinfo -h -o %T 2> /dev/null | head -1 || true)
  case "$state" in idle*|mixed*|allocated*) break ;; esac
  sleep 0.2
done
echo "slurm_test: cluster up ($host, node $state, ports $ctl_port/$((ctl_port + 1)))"

camp="$work/campaign.yaml"
cat > "$camp" <<'YAML'
campaign: slurm-ci
runs: 8
seed_base: 7700
sorties: 1
hours: 1
wind: {mean_mps: [0, 5], gust_mps: [0, 1.5]}
faults:
  - {type: gps_outage, probability: 0.5, phase: [mission, return, approach, descent], start_s: [0, 5], duration_s: [5, 30]}
  - {type: tag_occlusion, probability: 0.4, phase: descent, start_s: [0, 2], duration_s: [1, 4], fraction: [0.5, 1]}
  - {type: motor_efficiency, probability: 0.3, phase: mission, motor: [0, 3], factor: [0.75, 0.95]}
YAML
job=$(sbatch --parsable --array=0-3 --chdir="$here" --output="$work/logs/task-%a.out" \
  --export=ALL,ROOST="$roost",CAMPAIGN="$camp",OUT="$work/slurm" deploy/slurm/campaign.sbatch)
echo "slurm_test: submitted array job $job (4 tasks)"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$job" 2> /dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$job" 2> /dev/null)" ] || { echo "slurm_test: job $job still queued after 10 min"; squeue; exit 1; }
for k in 0 1 2 3; do
  [ -s "$work/slurm/shard-$k/outcomes.jsonl" ] || { echo "slurm_test: shard $k wrote no outcomes"; cat "$work/logs/task-$k.out" || true; exit 1; }
done
"$roost" campaign merge --runs 8 --out "$work/merged" "$work"/slurm/shard-* > /dev/null
"$roost" campaign "$camp" --jobs 2 --out "$work/local" > /dev/null 2>&1 || [ $? -eq 1 ]
if ! cmp "$work/local/outcomes.jsonl" "$work/merged/outcomes.jsonl"; then
  echo "slurm_test: FAIL: the merged Slurm shards differ from the local run"
  diff "$work/local/outcomes.jsonl" "$work/merged/outcomes.jsonl" | head -20
  exit 1
fi
echo "slurm_test: ok: 4 array tasks on a real Slurm, merged outcomes of 8 runs byte-identical to a local --jobs 2 run"
