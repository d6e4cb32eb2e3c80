# Warning sets. jaco_strict_warnings() is for the freestanding code (protocol
# library and firmware core): it adds -Wconversion -Wdouble-promotion, which
# catch silent narrowing and float->double promotion (soft-float on an M4F).
function(jaco_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    $<$<COMPILE_LANGUAGE:C>:-Wstrict-prototypes -Wmissing-prototypes>)
  if(JACO_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

function(jaco_strict_warnings target)
  jaco_warnings(${target})
  target_compile_options(${target} PRIVATE -Wconversion -Wdouble-promotion
    -Wsign-conversion -Wcast-align -Wundef)
endfunction()
