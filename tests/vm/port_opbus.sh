# vm_port_opbus, inside the VM (busybox sh; jaco-vm-run): the port's test
# program against vcan0/vcan1, candump beside it to check the port's log, then
# the same program on a kernel whose CAN modules are unloaded.
rc=0
# Every data and error frame on vcan0, in candump's own log format.
candump -L vcan0,0:0,#FFFFFFFF >/tmp/out/candump.log 2>/tmp/out/candump.err &
cd_pid=$!
sleep 0.5
test_port_opbus /tmp/out/opbus.log || rc=1
sleep 0.3
kill $cd_pid; wait $cd_pid

# The port's log: candump -l lines, and its id#data in candump's order.
echo "log: $(wc -l </tmp/out/opbus.log) lines of the port, $(wc -l </tmp/out/candump.log) of candump"
bad=$(grep -cvE '^\([0-9]{10}\.[0-9]{6}\) vcan0 ([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]{2})*$' /tmp/out/opbus.log)
[ "$bad" -eq 0 ] || { echo "FAIL: $bad lines of the port's log are not candump -l lines"; rc=1; }
[ "$(wc -l </tmp/out/opbus.log)" -ge 500 ] || { echo "FAIL: the port's log is short"; rc=1; }
awk 'NR == FNR { want[++n] = $3; next }
     i < n && $3 == want[i + 1] { i++ }
     END { if (i != n) { printf "FAIL: port log line %d (%s) not in candump'"'"'s log in order\n", i + 1, want[i + 1]; exit 1 }
           printf "port log: all %d frames found in candump'"'"'s log in order\n", n }' \
  /tmp/out/opbus.log /tmp/out/candump.log || rc=1
# Both write one error frame the same way (candump prints them with -L as a frame).
grep -q ' 20000004#0010000000000000$' /tmp/out/candump.log || { echo "FAIL: candump did not log the passive report"; rc=1; }
grep -q ' 20000004#0010000000000000$' /tmp/out/opbus.log || { echo "FAIL: the port did not log the passive report"; rc=1; }

# No AF_CAN: what a user on a kernel without CAN sees.
rmmod can_raw && rmmod can || { echo "FAIL: cannot unload can_raw / can"; rc=1; }
test_port_opbus no-af-can || rc=1
exit $rc
