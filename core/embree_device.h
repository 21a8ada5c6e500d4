// The process's one Embree device (the only global state besides configuration).
#pragma once

#include <embree3/rtcore.h>

namespace lightcast {

// Created on first use, thread-safe; lives until the process ends.
RTCDevice embree_device();

// The widest ray packet this CPU's Embree build runs natively: 16, 8, 4 or 1.
int native_packet_width();

}  // namespace lightcast
