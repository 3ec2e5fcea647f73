#!/usr/bin/env bash
# The HIL link end to end (issue 21): the world and the stack in two processes over loopback.
#  1. TCP, signed: 20 s on the pad and the take-off; nothing lost or malformed either way,
#     HIL_SENSOR at 1 kHz, every frame signed and verified, and both processes' logs (the
#     stack's; the world's with its truth) replay bit for bit. The vehicle's drivers run with
#     the stack: its home store gets the take-off point; the world refuses driver settings.
#  2. A world that cannot feed the stack's inputs refuses the hello, and both ends say why.
#  3. UDP, with a stranger spraying garbage and a corrupted frame at the world's port: counted,
#     dropped, and the flight goes on.
#  4. A signed stack does not hear an unsigned world.
#  5. The ground station's kill switch: unsigned denied; signed, the motors stop in flight.
#  6. The companion role: the stack sends attitude setpoints to the world's emulated flight
#     controller, its log replays bit for bit; when it stops in flight, the controller lands
#     on its own and disarms, and only then does the world stop.
#   tests/hil_test.sh ROOST_BINARY        (run from the repository root)
set -euo pipefail
roost=$(realpath "${1:?usage: hil_test.sh ROOST}")
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Ports of this test's own: ctest may run another HIL test beside it.
base=$((20000 + ($$ % 20000)))

# 1 ------------------------------------------------------------------------------------------
"$roost" base keygen "$tmp/key" > /dev/null
MAVLINK_URL=tcp://127.0.0.1:$base ROOST=$roost WORLD_ARGS="--mavlink-key $tmp/key" \
  STACK_ARGS="--mavlink-key $tmp/key --driver-set home_store.path=$tmp/home.sqlite" \
  bash scripts/hil_pair.sh "$tmp/tcp" 20 --seed 3 --airframe-seed 0 > "$tmp/pair.txt" 2>&1 ||
  { cat "$tmp/pair.txt"; fail "the two-process run failed"; }
stack="$tmp/tcp/stack.txt"
world="$tmp/tcp/world.txt"
grep -q "bit-exact: 20000 ticks" "$tmp/tcp/replay.txt" || fail "replay: $(tail -2 "$tmp/tcp/replay.txt")"
# The world's own log (truth included) replays too: the world is a function of what it received.
"$roost" replay "$tmp/tcp/world" > "$tmp/world_replay.txt" 2>&1 || { tail -3 "$tmp/world_replay.txt"; fail "world replay"; }
grep -q "bit-exact" "$tmp/world_replay.txt" || fail "world replay: $(tail -2 "$tmp/world_replay.txt")"
"$roost" log export "$tmp/tcp/world/log-000.mcap" --channel /roost/sink/truth > "$tmp/truth.csv" 2>&1 ||
  fail "no truth in the world's log: $(head -2 "$tmp/truth.csv")"
for f in "$stack" "$world"; do
  grep -q "lost (sequence gaps) 0, CRC errors 0, bytes skipped 0" "$f" || fail "$f: $(grep 'HIL link' "$f")"
  # Not queue overflow: that counts stalls of this machine (another test beside it), not the link.
  grep -q "malformed 0, unknown stream 0," "$f" || fail "$f: $(grep 'side records' "$f")"
  grep -q "sends refused 0 " "$f" || fail "$f: $(grep 'side records' "$f")"
  grep -q "signed: unsigned dropped 0, bad signatures 0, replayed 0" "$f" || fail "$f: $(grep 'HIL link' "$f")"
done
sensors=$(sed -n 's/.*MAVLink in: \([0-9]*\) HIL_SENSOR.*/\1/p' "$stack")
[ "$sensors" -ge 19900 ] || fail "the stack got $sensors HIL_SENSOR in 20 s"
actuators=$(sed -n 's/.*HIL_GPS, \([0-9]*\) HIL_ACTUATOR_CONTROLS.*/\1/p' "$world")
[ "$actuators" -ge 19900 ] || fail "the world got $actuators HIL_ACTUATOR_CONTROLS in 20 s"
grep -q "sensor-to-actuator latency" "$world" || fail "no latency report"
homes=$(python3 -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute('SELECT COUNT(*) FROM home').fetchone()[0])" \
  "$tmp/home.sqlite") || fail "no home store beside the stack"
[ "$homes" -ge 1 ] || fail "the stack's home store holds no take-off point"
if "$roost" world serve --driver-set home_store.path=$tmp/x.sqlite --mavlink tcp://127.0.0.1:$((base + 5)) \
    --no-log > "$tmp/world_drivers.txt" 2>&1; then
  fail "the world took a vehicle driver's setting"
fi
grep -q "the world's process runs no vehicle drivers" "$tmp/world_drivers.txt" || fail "$(cat "$tmp/world_drivers.txt")"
echo "ok: 20 s over TCP, signed, $sensors HIL_SENSOR, $actuators HIL_ACTUATOR_CONTROLS, nothing lost, replay bit-exact"

# 2 ------------------------------------------------------------------------------------------
p2=$((base + 10))
"$roost" world serve --world schedules/hover1d_world.yaml --mavlink tcp://127.0.0.1:$p2 --hil-wait-s 20 \
  --no-log > "$tmp/refuse_world.txt" 2>&1 &
wpid=$!
if "$roost" run --mavlink tcp://127.0.0.1:$p2 --hil-wait-s 20 --airframe-seed 0 --seconds 5 --no-log \
    > "$tmp/refuse_stack.txt" 2>&1; then
  fail "the stack flew against a world without its sensors"
fi
if wait "$wpid"; then fail "the world accepted a stack it cannot feed"; fi
for f in "$tmp/refuse_stack.txt" "$tmp/refuse_world.txt"; do
  grep -q "stack input 'imu': world schedule schedules/hover1d_world.yaml has no output of that name" "$f" ||
    { cat "$tmp/refuse_world.txt" "$tmp/refuse_stack.txt"; fail "$f does not name the unbound input"; }
done
echo "ok: a world that cannot feed the stack refuses it, naming the input"

# 3 ------------------------------------------------------------------------------------------
p3=$((base + 20))
"$roost" world serve --mavlink udp://127.0.0.1:$p3 --hil-wait-s 20 --airframe-seed 0 --seed 4 --no-log \
  > "$tmp/udp_world.txt" 2>&1 &
wpid=$!
"$roost" run --mavlink udp://127.0.0.1:$p3 --hil-wait-s 20 --airframe-seed 0 --seed 4 --seconds 8 --no-log \
  > "$tmp/udp_stack.txt" 2>&1 &
spid=$!
sleep 3
python3 - "$p3" <<'EOF'
import socket, sys
port = int(sys.argv[1])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
# Garbage, a MAVLink 2 frame with a wrong CRC, a truncated frame, a MAVLink 1 frame.
frames = [bytes(range(256)) * 4,
          bytes([0xFD, 9, 0, 0, 7, 1, 1, 0, 0, 0]) + bytes(9) + b'\x00\x00',
          bytes([0xFD, 30, 0, 0, 8, 1, 1, 93, 0, 0]) + bytes(5),
          bytes([0xFE, 9, 0, 1, 1, 0]) + bytes(9) + b'\x12\x34']
for i in range(50):
    for f in frames:
        s.sendto(f, ('127.0.0.1', port))
EOF
wait "$spid" || { cat "$tmp/udp_stack.txt"; fail "the stack's UDP run failed"; }
wait "$wpid" || { cat "$tmp/udp_world.txt"; fail "the world's UDP run failed"; }
line=$(grep "HIL link (world side)" "$tmp/udp_world.txt")
skipped=$(echo "$line" | sed -n 's/.*bytes skipped \([0-9]*\).*/\1/p')
crc=$(echo "$line" | sed -n 's/.*CRC errors \([0-9]*\).*/\1/p')
[ "$skipped" -gt 1000 ] || fail "garbage not counted: $line"
actuators=$(echo "$line" | sed -n 's/.*HIL_GPS, \([0-9]*\) HIL_ACTUATOR_CONTROLS.*/\1/p')
[ "$actuators" -ge 7000 ] || fail "the flight stopped under garbage: $line"
echo "ok: UDP under garbage: $skipped bytes skipped, $crc CRC errors, $actuators actuator frames taken"

# 4 ------------------------------------------------------------------------------------------
# The stack requires signed frames; a world without the key is not heard.
p4=$((base + 30))
"$roost" world serve --mavlink tcp://127.0.0.1:$p4 --hil-wait-s 20 --airframe-seed 0 --no-log > "$tmp/unsigned_world.txt" 2>&1 &
wpid=$!
"$roost" run --mavlink tcp://127.0.0.1:$p4 --mavlink-key "$tmp/key" --hil-wait-s 20 --airframe-seed 0 --seconds 4 --no-log \
  > "$tmp/unsigned_stack.txt" 2>&1 || { cat "$tmp/unsigned_stack.txt"; fail "the signed stack's run failed"; }
wait "$wpid" || true
line=$(grep "HIL link (stack side)" "$tmp/unsigned_stack.txt")
dropped=$(echo "$line" | sed -n 's/.*unsigned dropped \([0-9]*\).*/\1/p')
echo "$line" | grep -q "MAVLink in: 0 HIL_SENSOR" || fail "unsigned sensor frames were taken: $line"
[ "$dropped" -ge 3900 ] || fail "unsigned frames not counted: $line"
echo "ok: a signed stack drops the $dropped unsigned frames of a world without the key"

# 5 ------------------------------------------------------------------------------------------
# The operator's kill switch from a ground station: unsigned, denied and counted; signed, the
# motors stop (failure reason 4 in the stack's log) and the world sees the vehicle fall.
p5=$((base + 40))
g5=$((base + 50))
"$roost" world serve --mavlink tcp://127.0.0.1:$p5 --mavlink-key "$tmp/key" --hil-wait-s 20 --airframe-seed 0 --seed 2 \
  --no-log > "$tmp/kill_world.txt" 2>&1 &
wpid=$!
"$roost" gcs udp://127.0.0.1:$g5 --kill-after-s 5 --seconds 20 > "$tmp/gcs_unsigned.txt" 2>&1 &
gpid=$!
"$roost" run --mavlink tcp://127.0.0.1:$p5 --gcs udp://127.0.0.1:$g5 --mavlink-key "$tmp/key" --hil-wait-s 20 \
  --airframe-seed 0 --seed 2 --seconds 35 --log "$tmp/kill_stack" > "$tmp/kill_stack.txt" 2>&1 &
spid=$!
if wait "$gpid"; then cat "$tmp/gcs_unsigned.txt"; fail "an unsigned kill switch was accepted"; fi
grep -q "kill switch: denied" "$tmp/gcs_unsigned.txt" || { cat "$tmp/gcs_unsigned.txt"; fail "no denial"; }
"$roost" gcs udp://127.0.0.1:$g5 --mavlink-key "$tmp/key" --kill-after-armed-s 15 --seconds 33 > "$tmp/gcs_signed.txt" 2>&1 ||
  { cat "$tmp/gcs_signed.txt"; fail "the signed kill switch was not accepted"; }
wait "$spid" || { tail -5 "$tmp/kill_stack.txt"; fail "the stack's run failed"; }
wait "$wpid" || true
grep -q "kill switch: accepted" "$tmp/gcs_signed.txt" || { cat "$tmp/gcs_signed.txt"; fail "no acceptance"; }
grep -q "kill commands 2 (1 unauthenticated, denied)" "$tmp/kill_stack.txt" ||
  fail "$(grep 'ground station' "$tmp/kill_stack.txt")"
reason=$("$roost" log export "$tmp/kill_stack/log-000.mcap" --channel /roost/output/master.status 2>/dev/null |
  awk -F, 'NR==1{for(i=1;i<=NF;i++) if($i=="failure_reason") c=i} NR>1 && $c!=0 && !r {r=$c} END{print r}')
[ "$reason" = "4" ] || fail "the stack's failure reason after the kill: '$reason' (want 4, operator kill)"
grep -q "touch-down 1 .*(crashed)" "$tmp/kill_world.txt" || grep -q "^touch-down" "$tmp/kill_world.txt" ||
  fail "the world did not see the vehicle come down: $(grep touch "$tmp/kill_world.txt")"
echo "ok: the kill switch: unsigned denied, signed accepted, motors stopped (failure reason 4), the vehicle fell"

# 6 ------------------------------------------------------------------------------------------
p6=$((base + 60))
"$roost" world serve --role companion --mavlink tcp://127.0.0.1:$p6 --hil-wait-s 20 --airframe-seed 0 --seed 6 \
  --log "$tmp/comp_world" > "$tmp/comp_world.txt" 2>&1 &
wpid=$!
"$roost" run --role companion --mavlink tcp://127.0.0.1:$p6 --hil-wait-s 20 --airframe-seed 0 --seed 6 --seconds 24 \
  --log "$tmp/comp_stack" > "$tmp/comp_stack.txt" 2>&1 || { tail -5 "$tmp/comp_stack.txt"; fail "the companion's run failed"; }
wait "$wpid" || { tail -5 "$tmp/comp_world.txt"; fail "the world (flight controller) failed"; }
"$roost" replay "$tmp/comp_stack" > "$tmp/comp_replay.txt" 2>&1 || { tail -3 "$tmp/comp_replay.txt"; fail "companion replay"; }
grep -q "bit-exact: 24000 ticks" "$tmp/comp_replay.txt" || fail "companion replay: $(tail -2 "$tmp/comp_replay.txt")"
for f in "$tmp/comp_stack.txt" "$tmp/comp_world.txt"; do
  grep -q "lost (sequence gaps) 0, CRC errors 0, bytes skipped 0" "$f" || fail "$f: $(grep 'HIL link' "$f")"
  grep -q "non-finite dropped 0" "$f" || fail "$f: $(grep 'companion role' "$f")"
done
setpoints=$(sed -n 's/.*SET_ATTITUDE_TARGET in \([0-9]*\),.*/\1/p' "$tmp/comp_world.txt")
[ "$setpoints" -ge 4750 ] || fail "the controller got $setpoints SET_ATTITUDE_TARGET in 24 s (200 Hz)"
reports=$(sed -n 's/.*ATTITUDE_TARGET in \([0-9]*\), non-finite.*/\1/p' "$tmp/comp_stack.txt")
[ "$reports" -ge 1150 ] || fail "the companion got $reports ATTITUDE_TARGET in 24 s (50 Hz)"
grep -q "^flight controller at .*: armed$" "$tmp/comp_world.txt" || fail "never armed: $(grep 'flight controller' "$tmp/comp_world.txt")"
grep -q "failsafe: companion lost, landing on its own" "$tmp/comp_world.txt" ||
  fail "no failsafe when the companion stopped: $(grep 'flight controller' "$tmp/comp_world.txt")"
grep -q "^flight controller at .*: disarmed, failsafe: landed" "$tmp/comp_world.txt" ||
  fail "the controller did not land and disarm: $(grep 'flight controller' "$tmp/comp_world.txt")"
grep "^touch-down" "$tmp/comp_world.txt" | grep -vq "crashed" || fail "no safe touch-down: $(grep touch "$tmp/comp_world.txt")"
echo "ok: companion role: $setpoints setpoints, $reports reports, replay bit-exact; the controller landed alone: $(grep '^touch-down' "$tmp/comp_world.txt" | tail -1)"
