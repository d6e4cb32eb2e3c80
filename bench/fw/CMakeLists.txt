# bench-fw-realtime: jaco-fw at 500 Hz against hostsim in realtime for 60 s
# (script; prints measured timing, not a test).
file(COPY bench_fw_realtime.sh DESTINATION ${CMAKE_BINARY_DIR}/bin
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
