#!/usr/bin/env bash
# Starts or stops a single-node Slurm (munged, slurmctld, slurmd) on this host for the cohort tests.
#   local_slurm.sh start STATE_DIR   -> prints SLURM_CONF=STATE_DIR/slurm.conf once `sinfo` shows the node idle
#   local_slurm.sh stop STATE_DIR    -> stops the daemons it started (by the pids it recorded)
# Needs root and Debian's slurm-wlm and munge (.ci/install-deps installs them). Exit 1 with a reason on
# stderr when Slurm cannot start here; the tests then skip.
set -euo pipefail
cmd=${1:?usage: local_slurm.sh start|stop STATE_DIR}
state=${2:?usage: local_slurm.sh start|stop STATE_DIR}
here=$(cd "$(dirname "$0")" && pwd)

stop() {
  for f in slurmd slurmctld munged; do
    if [ -f "$state/$f.started" ]; then
      pid=$(cat "$state/$f.started")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      rm -f "$state/$f.started"
    fi
  done
}

if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "unknown command '$cmd' (start or stop)" >&2; exit 2; }

for exe in munged slurmctld slurmd sbatch sinfo; do
  command -v "$exe" >/dev/null || { echo "$exe not found (install slurm-wlm and munge)" >&2; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurmctld and slurmd need root here" >&2; exit 1; }
mkdir -p "$state/ctld" "$state/spool"
host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
# Ports away from the defaults, so a real Slurm on the host is not disturbed.
sed -e "s|@HOST@|$host|g" -e "s|@STATE@|$state|g" -e "s|@CPUS@|$cpus|g" -e "s|@MEM_MB@|$mem_mb|g" \
    -e "s|@CTLD_PORT@|${MF_SLURMCTLD_PORT:-16817}|g" -e "s|@SLURMD_PORT@|${MF_SLURMD_PORT:-16818}|g" \
    "$here/slurm.conf.in" > "$state/slurm.conf"
export SLURM_CONF="$state/slurm.conf"

# munged: reuse a running one (its socket answers), else start ours with the packaged key.
if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
  [ -r /etc/munge/munge.key ] || { echo "no /etc/munge/munge.key (reinstall munge)" >&2; exit 1; }
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown -R munge: /run/munge /var/log/munge /var/lib/munge /etc/munge 2>/dev/null || true
  if id munge >/dev/null 2>&1; then runas=(runuser -u munge --); else runas=(); fi
  "${runas[@]}" munged --force >"$state/munged.out" 2>&1 || { echo "munged did not start: $(cat "$state/munged.out")" >&2; exit 1; }
  for _ in $(seq 50); do [ -f /run/munge/munged.pid ] && break; sleep 0.1; done
  cat /run/munge/munged.pid > "$state/munged.started" 2>/dev/null || true
  munge -n </dev/null | unmunge >/dev/null 2>&1 || { echo "munge does not answer" >&2; stop; exit 1; }
fi

slurmctld -f "$SLURM_CONF" -i >"$state/slurmctld.out" 2>&1 || { echo "slurmctld did not start: $(tail -3 "$state/slurmctld.log" 2>/dev/null)" >&2; stop; exit 1; }
for _ in $(seq 50); do [ -f "$state/slurmctld.pid" ] && break; sleep 0.1; done
cp "$state/slurmctld.pid" "$state/slurmctld.started"
slurmd -f "$SLURM_CONF" >"$state/slurmd.out" 2>&1 || { echo "slurmd did not start: $(tail -3 "$state/slurmd.log" 2>/dev/null)" >&2; stop; exit 1; }
for _ in $(seq 50); do [ -f "$state/slurmd.pid" ] && break; sleep 0.1; done
cp "$state/slurmd.pid" "$state/slurmd.started"

for _ in $(seq 100); do
  if sinfo -h -N -o "%T" 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    echo "SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.2
done
echo "the node did not come up: $(sinfo -h -N 2>&1 | head -2); $(tail -3 "$state/slurmctld.log" 2>/dev/null)" >&2
stop
exit 1
