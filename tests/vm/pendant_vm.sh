# vm_pendant, inside the VM (busybox sh, through tests/vm/jaco-vm-run): jaco-pendant on vcan0
# with candump beside it. The frames candump saw are checked by pendant_check (the core's
# CRC-8): the period (+-20 % on average), counters incrementing and wrapping, CRCs valid,
# `heartbeat off` silencing every frame, `corrupt crc 1` making exactly one bad frame; the
# controller's side is played with cansend (frames made by the core's encoders through
# pendant_check status / emcy): `wait state RUNNING` and `wait emcy OP_CRC` satisfied by them.
# Needs on PATH: jaco-pendant pendant_check candump cansend. Ends "vm_pendant: N passed, M failed".
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok: $*"; }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
# field ID NAME: a number of pendant_check's line for ID
field() { awk -v id="$2" -v k="$3" '$2 == id { for (i = 3; i < NF; i += 2) if ($i == k) print $(i + 1) }' "$1"; }
# in_range X LO HI (decimals)
in_range() { awk -v x="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(x != "" && x >= lo && x <= hi) }'; }
O=/tmp/out

# ---- 1: periodic frames, 3 s at 10 ms: about 300 periods, every counter wraps once
cat >s1.txt <<'S'
0 enable enabled
0 axes 100 -100 350 -350 1 -1
3 end
S
candump -L vcan0 >$O/cd1.log 2>$O/cd1.err &
cdp=$!
sleep 0.5
jaco-pendant --interface vcan0 --script s1.txt --log $O/p1.log --quiet
rc=$?
sleep 0.3
kill $cdp; wait $cdp 2>/dev/null
[ $rc -eq 0 ] && ok "1: jaco-pendant exit 0" || bad "1: jaco-pendant exit $rc"
pendant_check 16 $O/cd1.log >$O/check1.txt
cat $O/check1.txt
for id in 710 190 290 390; do
  n=$(field $O/check1.txt $id frames)
  m=$(field $O/check1.txt $id mean_ms)
  in_range "$n" 250 320 && ok "1: $id: $n frames" || bad "1: $id: $n frames (250..320 expected)"
  in_range "$m" 8 12 && ok "1: $id: mean period $m ms" || bad "1: $id: mean period $m ms (10 +-20 %)"
  [ "$(field $O/check1.txt $id bad_len)" = 0 ] || bad "1: $id: frames of the wrong length"
  if [ $id != 710 ]; then
    [ "$(field $O/check1.txt $id bad_crc)" = 0 ] && ok "1: $id: every CRC valid" || bad "1: $id: bad CRCs"
    [ "$(field $O/check1.txt $id bad_counter)" = 0 ] && ok "1: $id: counter +1 each frame" || bad "1: $id: counter steps"
    w=$(field $O/check1.txt $id wraps)
    in_range "$w" 1 2 && ok "1: $id: counter wrapped $w time(s)" || bad "1: $id: counter wrapped '$w' times"
  fi
done
# The tool's own log holds what candump saw, frame for frame.
awk '{ print $3 }' $O/p1.log >p1.ids
awk '$3 ~ /^(710|190|290|390)#/ { print $3 }' $O/cd1.log >c1.ids
if cmp -s p1.ids c1.ids && [ -s p1.ids ]; then ok "1: --log equals candump ($(wc -l <p1.ids) frames)"; else bad "1: --log differs from candump"; fi
grep -qE '^\([0-9]{10}\.[0-9]{6}\) vcan0 [0-9A-F]{3}#([0-9A-F]{2})*$' $O/p1.log && \
  [ "$(grep -cvE '^\([0-9]{10}\.[0-9]{6}\) vcan0 [0-9A-F]{3}#([0-9A-F]{2})*$' $O/p1.log)" = 0 ] && \
  ok "1: --log lines are candump -l lines" || bad "1: --log format"
grep -q ' 290#6400[0-9A-F]\{12\}$' $O/cd1.log && ok "1: x = 100 in 0x290" || bad "1: axes not in 0x290"

# ---- 2: heartbeat off silences everything; corrupt crc 1 makes exactly one bad frame
cat >s2.txt <<'S'
0 enable enabled
0.5 corrupt crc 1
0.5 heartbeat off
0.5 heartbeat on
0.5 end
S
candump -L vcan0 >$O/cd2.log 2>/dev/null &
cdp=$!
sleep 0.5
jaco-pendant --interface vcan0 --script s2.txt >$O/out2.txt
rc=$?
sleep 0.3
kill $cdp; wait $cdp 2>/dev/null
[ $rc -eq 0 ] && ok "2: jaco-pendant exit 0" || bad "2: jaco-pendant exit $rc"
pendant_check 16 $O/cd2.log >$O/check2.txt
cat $O/check2.txt
for id in 710 190 290 390; do
  g=$(field $O/check2.txt $id max_gap_ms)
  in_range "$g" 450 650 && ok "2: $id silent for $g ms" || bad "2: $id longest gap $g ms (about 500 expected)"
done
[ "$(field $O/check2.txt 190 bad_crc)" = 1 ] && ok "2: exactly one bad CRC on 0x190" || \
  bad "2: $(field $O/check2.txt 190 bad_crc) bad CRCs on 0x190"
for id in 290 390; do
  [ "$(field $O/check2.txt $id bad_crc)" = 0 ] || bad "2: a bad CRC on $id"
done
[ "$(field $O/check2.txt 190 bad_counter)" = 0 ] && ok "2: counters go on after the silence" || bad "2: counter steps"

# ---- 3: the controller's side with cansend: waits satisfied by the frames it sends
SAFE=$(pendant_check status 1 6 2 0 0 0)        # state SAFE, op DISARMED
RUNNING=$(pendant_check status 1 4 4 0 3 1)     # state RUNNING, op ENABLED, permit + torque
STOPPING=$(pendant_check status 1 5 2 106 2 2)  # state STOPPING, op DISARMED, reason OP_CRC
EMCY=$(pendant_check emcy 1 106 5 0)            # reason OP_CRC
BADCRC=$(echo "$RUNNING" | sed 's/..$/00/')
echo "controller frames: $SAFE $RUNNING $STOPPING $EMCY (bad: $BADCRC)"
cat >s3.txt <<'S'
0 enable enabled
0 wait state RUNNING 20
0 corrupt crc 1
0 wait emcy OP_CRC 20
0.1 end
S
jaco-pendant --interface vcan0 --script s3.txt >$O/out3.txt 2>&1 &
pp=$!
sleep 1
cansend vcan0 "$SAFE"
sleep 0.3
cansend vcan0 "$BADCRC"
sleep 0.3
cansend vcan0 "$RUNNING"
sleep 0.5
cansend vcan0 "$STOPPING"
cansend vcan0 "$EMCY"
i=0
while kill -0 $pp 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
wait $pp
rc=$?
cat $O/out3.txt
[ $rc -eq 0 ] && ok "3: waits satisfied, exit 0" || bad "3: jaco-pendant exit $rc"
grep -q 'controller state=SAFE op=DISARMED' $O/out3.txt && ok "3: SAFE printed" || bad "3: SAFE not printed"
grep -q 'controller frame 0x181 with a bad length or CRC' $O/out3.txt && ok "3: bad CRC frame reported" || bad "3: bad CRC frame"
grep -q 'wait state=RUNNING: seen after' $O/out3.txt && ok "3: wait state RUNNING seen" || bad "3: wait state"
[ "$(grep -c 'controller state=RUNNING' $O/out3.txt)" = 1 ] || bad "3: RUNNING printed more or less than once"
grep -q 'reaction corrupt=crc\*1: [0-9.]* ms' $O/out3.txt && ok "3: reaction time printed" || bad "3: no reaction time"
grep -q 'controller emcy code=0x8200 reason=OP_CRC' $O/out3.txt && ok "3: EMCY printed" || bad "3: EMCY"
grep -q 'wait emcy=OP_CRC: seen after' $O/out3.txt && ok "3: wait emcy OP_CRC seen" || bad "3: wait emcy"

# ---- 4: a wait that times out exits 4; an interface that does not exist exits 3
printf '0 wait op ENABLED 0.5\n0 end\n' >s4.txt
jaco-pendant --interface vcan0 --script s4.txt >$O/out4.txt 2>&1
rc=$?
[ $rc -eq 4 ] && grep -q 's4.txt:1: wait op=ENABLED timed out' $O/out4.txt && ok "4: wait timeout exit 4" || \
  { bad "4: wait timeout exit $rc"; cat $O/out4.txt; }
jaco-pendant --interface vcan9 --script s4.txt >$O/out5.txt 2>&1
rc=$?
[ $rc -eq 3 ] && grep -q "no CAN interface 'vcan9'" $O/out5.txt && ok "4: no interface exit 3" || \
  { bad "4: no interface exit $rc"; cat $O/out5.txt; }

echo "vm_pendant: $pass passed, $fail failed"
[ $fail -eq 0 ] && [ $pass -gt 0 ]
