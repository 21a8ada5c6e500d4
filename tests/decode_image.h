// An encoded image read back by OpenImageIO from memory, for tests of the encoders: the samples
// as the file stores them (straight alpha: no premultiplying on reading) and the file's spec.
#pragma once

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace lightcast::test_images {

struct Decoded {
  OIIO::ImageSpec spec;
  std::vector<float> floats;   // read as FLOAT
  std::vector<uint16_t> ints;  // read as UINT8 (in the low byte) or UINT16
};

// `name`'s extension tells OIIO the format; `type` is FLOAT, UINT8 or UINT16.
inline Decoded decode_image(const std::string& bytes, const std::string& name,
                            OIIO::TypeDesc type) {
  OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  // OIIO 2.4 ignores the ioproxy argument when a config is given unless the config names it too.
  void* proxy = &reader;
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  auto in = OIIO::ImageInput::open(name, &config, &reader);
  if (!in) throw std::runtime_error("cannot decode " + name + ": " + OIIO::geterror());
  Decoded d;
  d.spec = in->spec();
  const size_t n = d.spec.image_pixels() * d.spec.nchannels;
  bool ok;
  if (type == OIIO::TypeDesc::FLOAT) {
    d.floats.resize(n);
    ok = in->read_image(0, 0, 0, d.spec.nchannels, OIIO::TypeDesc::FLOAT, d.floats.data());
  } else if (type == OIIO::TypeDesc::UINT8) {
    std::vector<uint8_t> b(n);
    ok = in->read_image(0, 0, 0, d.spec.nchannels, OIIO::TypeDesc::UINT8, b.data());
    d.ints.assign(b.begin(), b.end());
  } else {
    d.ints.resize(n);
    ok = in->read_image(0, 0, 0, d.spec.nchannels, OIIO::TypeDesc::UINT16, d.ints.data());
  }
  if (!ok) throw std::runtime_error("cannot read pixels of " + name + ": " + in->geterror());
  return d;
}

}  // namespace lightcast::test_images
