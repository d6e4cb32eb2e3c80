// hostsim proto: the protocol library's headers for C++ code. rs_link.h declares a function
// named like a struct tag (rs_stream_stats), which g++ -Wshadow reports in C++ only.
#pragma once

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
extern "C" {
#include "rs485/rs485.h"
}
#pragma GCC diagnostic pop
