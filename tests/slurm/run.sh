#!/usr/bin/env bash
# `illum batch` under a real Slurm: a single-node cluster started in a temporary folder (no
# systemd), a job array over a manifest of generated models plus a broken file, and the checks of
# docs/batch.md's guarantees: every item in exactly one report, in shard j mod 4; outputs whole
# PNGs; the broken file failed with exit 3 and nothing else failed; a second submission skips
# everything; a deleted output is rendered again by rerunning one array index, and only it.
#
# Run from the repository root: `bash tests/slurm/run.sh` (as root, since the daemons run as
# root; .ci/run does). Installs Debian's slurm-wlm and munge where they are missing.
set -euo pipefail
cd "$(dirname "$0")/../.."

fail() { echo "slurm test: FAILED: $*" >&2; exit 1; }
note() { echo "slurm test: $*"; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    [ "$(id -u)" = 0 ] || fail "slurm-wlm and munge are missing and this is not root"
    note "installing slurm-wlm and munge"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

# ILLUM names a built binary; else the dev build of this tree.
if [ -z "${ILLUM:-}" ]; then
    cargo build -q --locked -p illum
    ILLUM="$PWD/target/debug/illum"
fi

T="$(mktemp -d /tmp/illum-slurm.XXXXXX)"
chmod 755 "$T"
mkdir -p "$T/state" "$T/spool" "$T/log" "$T/munge" "$T/lib/sub"

stop() {
    # Each daemon by the PID it recorded, then the folder.
    for pidfile in "$T/slurmd.pid" "$T/slurmctld.pid" "$T/munge/munged.pid"; do
        if [ -s "$pidfile" ]; then
            pid="$(cat "$pidfile")"
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        fi
    done
    if [ "${KEEP:-}" = 1 ]; then note "kept $T"; else rm -rf "$T"; fi
}
trap stop EXIT

# munge: a fresh key, its own socket.
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$T/munge"
chmod 400 "$T/munge/munge.key"
munged -F --force --key-file="$T/munge/munge.key" --socket="$T/munge/munge.socket" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/log/munged.log" \
    --seed-file="$T/munge/munged.seed" >"$T/log/munged.out" 2>&1 &
for _ in $(seq 50); do [ -S "$T/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$T/munge/munge.socket" ] || fail "munged did not start: $(cat "$T/log/munged.log" 2>/dev/null)"

# Ports from the PID, so that two runs on one machine do not meet.
port=$((20000 + ($$ % 5000) * 2))
cat >"$T/slurm.conf" <<CONF
ClusterName=illumtest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MinJobAge=600
NodeName=localhost CPUs=$(nproc) State=UNKNOWN
PartitionName=batch Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"

slurmctld -D >"$T/log/slurmctld.out" 2>&1 &
slurmd -D -N localhost >"$T/log/slurmd.out" 2>&1 &
for _ in $(seq 100); do
    sinfo -h -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)' && break
    sleep 0.2
done
sinfo -h -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)' ||
    fail "the node did not come up: $(tail -5 "$T/log/slurmctld.log" "$T/log/slurmd.log" 2>&1)"
note "cluster up ($(sinfo -V))"

# The library: small generated models, a scene, and a broken file (indices out of range).
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' >"$T/lib/tetra.obj"
printf 'v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n' >"$T/lib/sub/quad.obj"
printf 'v 0 0 0\nf 1 2 3\n' >"$T/lib/broken.obj"
printf '[[object]]\nmesh = "torus"\n' >"$T/lib/torus.toml"
printf '[[object]]\nmesh = "teapot"\nsegments = 4\n' >"$T/lib/sub/teapot.toml"
printf '\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f' >"$T/lib/sub/tri.bin"
cat >"$T/lib/sub/tri.gltf" <<'GLTF'
{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
 "buffers":[{"uri":"tri.bin","byteLength":36}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}]}
GLTF
"$ILLUM" batch plan "$T/lib" --width 64 --height 48 >"$T/manifest.jsonl"
items=$(wc -l <"$T/manifest.jsonl")
[ "$items" = 6 ] || fail "planned $items items, expected 6"
broken_line=$(grep -n '"id":"broken.obj"' "$T/manifest.jsonl" | cut -d: -f1)
broken_line=$((broken_line - 1))

cat >"$T/job.sh" <<JOB
#!/bin/bash
#SBATCH --job-name=illum-batch
#SBATCH --output=$T/log/job-%A_%a.out
#SBATCH --cpus-per-task=1
exec "$ILLUM" batch "$T/manifest.jsonl" --out "$T/out" --report "$T/reports"
JOB

# sbatch --wait exits with the highest exit code of the array's tasks.
submit() {
    set +e
    sbatch --wait --quiet --parsable "$@" "$T/job.sh" >"$T/jobid" 2>"$T/sbatch.err"
    rc=$?
    set -e
    jobid="$(cut -d';' -f1 <"$T/jobid")"
}
task_exit() { # JOBID TASK -> the task's exit code
    scontrol show job "${1}_$2" 2>/dev/null | grep -o 'ExitCode=[0-9]*' | head -1 | cut -d= -f2
}

# Every report line: "line shard status".
report_lines() {
    for f in "$T"/reports/shard-*.jsonl; do
        while IFS= read -r l; do
            j=$(grep -o '"line":[0-9]*' <<<"$l" | cut -d: -f2)
            s=$(grep -o '"shard":"[0-9/]*"' <<<"$l" | cut -d'"' -f4)
            st=$(grep -o '"status":"[a-z]*"' <<<"$l" | cut -d'"' -f4)
            echo "$j $s $st $(basename "$f")"
        done <"$f"
    done
}

is_png() { # whole PNG: the signature first, IEND last
    [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] &&
        [ "$(tail -c 8 "$1" | head -c 4)" = IEND ]
}

note "submitting --array=0-3"
submit --array=0-3
[ "$rc" = 3 ] || fail "first submission exited $rc, expected 3: $(cat "$T/sbatch.err")"
broken_shard=$((broken_line % 4))
for k in 0 1 2 3; do
    e="$(task_exit "$jobid" "$k")"
    want=0; [ "$k" = "$broken_shard" ] && want=3
    [ "$e" = "$want" ] || fail "array task $k exited '$e', expected $want"
done
[ "$(ls "$T"/reports | wc -l)" = 4 ] || fail "reports: $(ls "$T/reports")"
report_lines >"$T/lines"
[ "$(wc -l <"$T/lines")" = "$items" ] || fail "$(wc -l <"$T/lines") report lines for $items items"
[ "$(cut -d' ' -f1 "$T/lines" | sort -n | uniq | wc -l)" = "$items" ] || fail "an item reported twice"
while read -r j s st f; do
    [ "$s" = "$((j % 4))/4" ] || fail "line $j in shard $s"
    [ "$f" = "shard-0000$((j % 4))-of-00004.jsonl" ] || fail "line $j in $f"
    if [ "$j" = "$broken_line" ]; then
        [ "$st" = failed ] || fail "the broken file is $st"
    else
        [ "$st" = rendered ] || fail "line $j is $st"
    fi
done <"$T/lines"
grep -q '"failure":"input"' "$T/reports/shard-0000${broken_shard}-of-00004.jsonl" ||
    fail "the broken file's failure is not 'input'"
pngs=0
while IFS= read -r p; do
    is_png "$p" || fail "$p is not a whole PNG"
    pngs=$((pngs + 1))
done < <(find "$T/out" -name '*.png')
[ "$pngs" = $((items - 1)) ] || fail "$pngs PNGs for $((items - 1)) good items"
[ ! -e "$T/out/.illum-staging" ] || fail "staging left behind"
"$ILLUM" batch status "$T/reports" >"$T/status" || true
grep -q "shards: 4 of 4 reported, 0 missing" "$T/status" || fail "status: $(cat "$T/status")"

note "submitting again: everything is skipped"
submit --array=0-3
[ "$rc" = 3 ] || fail "second submission exited $rc"
report_lines >"$T/lines"
while read -r j s st f; do
    want=skipped; [ "$j" = "$broken_line" ] && want=failed
    [ "$st" = "$want" ] || fail "second run: line $j is $st"
done <"$T/lines"

# One output deleted; its array index alone is rerun (the count comes from ILLUM_SHARD_COUNT,
# since a one-task array is not 0..3).
victim=$(grep -v broken "$T/manifest.jsonl" | head -1)
victim_line=$(($(grep -nF "$victim" "$T/manifest.jsonl" | cut -d: -f1) - 1))
victim_out=$(grep -o '"outputs":\["[^"]*"' <<<"$victim" | cut -d'"' -f4)
rm "$T/out/$victim_out"
k=$((victim_line % 4))
note "deleted $victim_out; rerunning array index $k"
submit --array="$k" --export=ALL,ILLUM_SHARD_COUNT=4
want=0; [ "$k" = "$broken_shard" ] && want=3
[ "$rc" = "$want" ] || fail "rerun of index $k exited $rc, expected $want"
is_png "$T/out/$victim_out" || fail "$victim_out not rendered again"
report_lines >"$T/lines"
rendered=$(awk '$3 == "rendered"' "$T/lines")
[ "$(awk '{print $1}' <<<"$rendered")" = "$victim_line" ] || fail "rendered on rerun: $rendered"
note "passed"
