#include "support/c3d_writer.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace motionkit::test {
namespace {

class Encoder {
 public:
  explicit Encoder(C3dProcessor p) : p_(p) {}
  void i16(std::string& out, int value) const {
    const auto v = static_cast<uint16_t>(static_cast<int16_t>(value));
    if (p_ == C3dProcessor::mips) {
      out += static_cast<char>(v >> 8);
      out += static_cast<char>(v & 0xFF);
    } else {
      out += static_cast<char>(v & 0xFF);
      out += static_cast<char>(v >> 8);
    }
  }
  void f32(std::string& out, double value) const {
    float f = static_cast<float>(value);
    if (p_ == C3dProcessor::dec) f *= 4.0f;
    const auto bits = std::bit_cast<uint32_t>(f);
    unsigned char b[4];
    switch (p_) {
      case C3dProcessor::intel: b[0] = bits & 0xFF; b[1] = (bits >> 8) & 0xFF; b[2] = (bits >> 16) & 0xFF; b[3] = bits >> 24; break;
      case C3dProcessor::mips: b[3] = bits & 0xFF; b[2] = (bits >> 8) & 0xFF; b[1] = (bits >> 16) & 0xFF; b[0] = bits >> 24; break;
      case C3dProcessor::dec: b[2] = bits & 0xFF; b[3] = (bits >> 8) & 0xFF; b[0] = (bits >> 16) & 0xFF; b[1] = bits >> 24; break;
    }
    out.append(reinterpret_cast<const char*>(b), 4);
  }

 private:
  C3dProcessor p_;
};

void pad_to_block(std::string& s) { s.resize((s.size() + 511) / 512 * 512, '\0'); }

}  // namespace

std::string make_c3d(const C3dSpec& spec) {
  const Encoder enc(spec.processor);
  const int points = static_cast<int>(spec.labels.size());
  const int frames = spec.coordinates.empty() ? spec.frames : static_cast<int>(spec.coordinates.front().rows());
  const double signed_scale = spec.float_storage ? -std::abs(spec.scale) : std::abs(spec.scale);

  // Parameter section: group POINT (id 1) and its parameters.
  std::string params;
  params += '\x01';
  params += '\x50';
  params += '\x00';  // number of blocks, patched below
  params += static_cast<char>(83 + (spec.processor == C3dProcessor::intel ? 1 : spec.processor == C3dProcessor::dec ? 2 : 3));
  auto entry = [&](const std::string& name, int id, const std::string& body) {
    params += static_cast<char>(name.size());
    params += static_cast<char>(id);
    params += name;
    enc.i16(params, static_cast<int>(body.size()) + 2);
    params += body;
  };
  entry("POINT", -1, std::string(1, '\0'));
  auto numeric = [&](const std::string& name, int type, double value) {
    std::string body;
    body += static_cast<char>(type);
    body += '\0';  // scalar
    if (type == 2) enc.i16(body, static_cast<int>(value));
    else enc.f32(body, value);
    body += '\0';  // description length
    entry(name, 1, body);
  };
  numeric("USED", 2, points);
  numeric("SCALE", 4, signed_scale);
  numeric("RATE", 4, spec.rate_hz);
  numeric("FRAMES", 2, frames);
  {
    std::string body;
    body += static_cast<char>(-1);
    body += '\x01';
    body += static_cast<char>(spec.units.size());
    body += spec.units;
    body += '\0';
    entry("UNITS", 1, body);
  }
  {
    size_t width = 4;
    for (const auto& l : spec.labels) width = std::max(width, l.size());
    std::string body;
    body += static_cast<char>(-1);
    body += '\x02';
    body += static_cast<char>(width);
    body += static_cast<char>(points);
    for (const auto& l : spec.labels) body += l + std::string(width - l.size(), ' ');
    body += '\0';
    entry("LABELS", 1, body);
  }
  for (const auto& [name, body] : spec.extra_point_parameters) entry(name, 1, body);
  pad_to_block(params);
  const int param_blocks = static_cast<int>(params.size() / 512);
  params[2] = static_cast<char>(param_blocks);
  const int data_block = 2 + param_blocks;  // header is block 1, parameters start at block 2

  std::string header;
  header += '\x02';
  header += '\x50';
  enc.i16(header, points);
  enc.i16(header, spec.analog_per_frame);
  enc.i16(header, spec.first_frame);
  enc.i16(header, spec.first_frame + frames - 1);
  enc.i16(header, 0);
  enc.f32(header, signed_scale);
  enc.i16(header, data_block);
  enc.i16(header, spec.analog_per_frame);
  enc.f32(header, spec.rate_hz);
  pad_to_block(header);

  std::string data;
  for (int f = 0; f < frames; ++f) {
    for (int p = 0; p < points; ++p) {
      const auto row = spec.coordinates[static_cast<size_t>(p)].row(f);
      const bool missing = row.array().isNaN().any();
      for (int k = 0; k < 3; ++k) {
        const double v = missing ? 0.0 : row(k);
        if (spec.float_storage) enc.f32(data, v);
        else enc.i16(data, static_cast<int>(std::lround(v / spec.scale)));
      }
      if (spec.float_storage) enc.f32(data, missing ? -1.0 : 0.0);
      else enc.i16(data, missing ? -1 : 0);
    }
    for (int a = 0; a < spec.analog_per_frame; ++a) {
      if (spec.float_storage) enc.f32(data, 0.0);
      else enc.i16(data, 0);
    }
  }
  pad_to_block(data);
  return header + params + data;
}

std::string c3d_parameter_body(int type, const std::vector<int>& dims, const std::string& value) {
  std::string body;
  body += static_cast<char>(type);
  body += static_cast<char>(dims.size());
  for (int d : dims) body += static_cast<char>(d);
  body += value;
  body += '\0';
  return body;
}

std::string c3d_int16(C3dProcessor processor, int value) {
  std::string out;
  Encoder(processor).i16(out, value);
  return out;
}

std::string c3d_float(C3dProcessor processor, double value) {
  std::string out;
  Encoder(processor).f32(out, value);
  return out;
}

size_t c3d_parameter_offset(const std::string& file, const std::string& name) {
  const std::string key = std::string(1, static_cast<char>(name.size())) + '\x01' + name;
  const size_t at = file.find(key, 512);
  if (at == std::string::npos) throw std::runtime_error("no parameter " + name);
  return at + key.size() + 2;
}

}  // namespace motionkit::test
