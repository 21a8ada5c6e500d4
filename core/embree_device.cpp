#include "core/embree_device.h"

#include <cstdio>
#include <stdexcept>

namespace lightcast {
namespace {

void report_error(void*, RTCError code, const char* message) {
  // A build stopped by its progress monitor (a cancelled request) is expected, and reported to
  // the caller by rtcGetDeviceError; it is not worth a line on stderr per cancelled render.
  if (code == RTC_ERROR_CANCELLED) return;
  // Embree reports misuse here; lightcast treats any of it as a bug in the caller, not user input.
  std::fprintf(stderr, "embree error %d: %s\n", static_cast<int>(code), message ? message : "");
}

RTCDevice make_device() {
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("cannot create the Embree device");
  rtcSetDeviceErrorFunction(device, report_error, nullptr);
  return device;
}

}  // namespace

RTCDevice embree_device() {
  static RTCDevice device = make_device();
  return device;
}

int native_packet_width() {
  static const int width = [] {
    RTCDevice d = embree_device();
    if (rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) return 16;
    if (rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) return 8;
    if (rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED)) return 4;
    return 1;
  }();
  return width;
}

}  // namespace lightcast
