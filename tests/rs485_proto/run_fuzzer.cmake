# Runs the rs485 decoder fuzzer on a writable copy of the shipped seed corpus.
#   -DFUZZER=<binary> -DSEED_DIR=<dir> -DWORK_DIR=<dir> -DSECONDS=<n>
if(NOT EXISTS "${FUZZER}")
  message(FATAL_ERROR "fuzzer not built: ${FUZZER}")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/corpus" "${WORK_DIR}/artifacts")
file(GLOB seeds "${SEED_DIR}/*")
file(COPY ${seeds} DESTINATION "${WORK_DIR}/corpus")
execute_process(
  COMMAND "${FUZZER}" -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=1024
          -artifact_prefix=${WORK_DIR}/artifacts/ ${WORK_DIR}/corpus
  RESULT_VARIABLE rc)
file(GLOB crashes "${WORK_DIR}/artifacts/*")
if(NOT rc EQUAL 0 OR crashes)
  message(FATAL_ERROR "fuzzer failed (exit ${rc}); artifacts: ${crashes}")
endif()
message(STATUS "fuzzer: ${SECONDS} s, no crashes")
