#include "support/c3d_writer.hpp"

#include <algorithm>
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

int group_id(const std::string& group) {
  static const char* const groups[] = {"POINT", "ANALOG", "EVENT", "TRIAL", "EVENTS"};
  for (int i = 0; i < 5; ++i) {
    if (group == groups[i]) return i + 1;
  }
  throw std::runtime_error("c3d_writer: no group " + group);
}

}  // namespace

std::string make_c3d(const C3dSpec& spec) {
  const Encoder enc(spec.processor);
  const int points = static_cast<int>(spec.labels.size());
  const int frames = spec.coordinates.empty() ? spec.frames : static_cast<int>(spec.coordinates.front().rows());
  const int channels = static_cast<int>(spec.analog_labels.size());
  const int analog_words = channels > 0 ? channels * spec.analog_ratio : spec.analog_per_frame;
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
  auto numbers = [&](int type, const std::vector<double>& values) {
    std::string value;
    for (double v : values) {
      if (type == 2) enc.i16(value, static_cast<int>(v));
      else enc.f32(value, v);
    }
    return c3d_parameter_body(type, {static_cast<int>(values.size())}, value);
  };
  auto scalar = [&](int type, double v) {
    std::string value;
    if (type == 2) enc.i16(value, static_cast<int>(v));
    else enc.f32(value, v);
    return c3d_parameter_body(type, {}, value);
  };
  bool analog_group = channels > 0, event_group = !spec.events.empty();
  for (const auto& extra : spec.extra_parameters) {
    analog_group = analog_group || std::get<0>(extra) == "ANALOG";
    event_group = event_group || std::get<0>(extra) == "EVENT";
  }
  if (analog_group) entry("ANALOG", -2, std::string(1, '\0'));
  if (channels > 0) {
    const int id = group_id("ANALOG");
    entry("USED", id, scalar(2, channels));
    entry("RATE", id, scalar(4, spec.rate_hz * spec.analog_ratio));
    entry("GEN_SCALE", id, scalar(4, spec.analog_gen_scale));
    entry("SCALE", id, numbers(4, spec.analog_scale));
    entry("OFFSET", id, numbers(2, spec.analog_offset));
    entry("LABELS", id, c3d_labels_body(spec.analog_labels));
    if (!spec.analog_units.empty()) entry("UNITS", id, c3d_labels_body(spec.analog_units));
  }
  if (event_group) entry("EVENT", -3, std::string(1, '\0'));
  if (!spec.events.empty()) {
    const int id = group_id("EVENT");
    const int n = static_cast<int>(spec.events.size());
    std::string times;
    std::vector<std::string> labels, contexts, descriptions;
    for (const auto& e : spec.events) {
      const double minutes = std::floor(e.t / 60.0);
      enc.f32(times, minutes);
      enc.f32(times, e.t - 60.0 * minutes);
      labels.push_back(e.label);
      contexts.push_back(e.context);
      descriptions.push_back(e.description);
    }
    entry("USED", id, scalar(2, n));
    entry("TIMES", id, c3d_parameter_body(4, {2, n}, times));
    entry("LABELS", id, c3d_labels_body(labels));
    entry("CONTEXTS", id, c3d_labels_body(contexts));
    entry("DESCRIPTIONS", id, c3d_labels_body(descriptions));
  }
  bool trial_group = false, events_group = false;
  for (const auto& extra : spec.extra_parameters) {
    const std::string& group = std::get<0>(extra);
    if (group == "TRIAL" && !trial_group) entry("TRIAL", -4, std::string(1, '\0')), trial_group = true;
    if (group == "EVENTS" && !events_group) entry("EVENTS", -5, std::string(1, '\0')), events_group = true;
    entry(std::get<1>(extra), group_id(group), std::get<2>(extra));
  }
  pad_to_block(params);
  const int param_blocks = static_cast<int>(params.size() / 512);
  params[2] = static_cast<char>(param_blocks);
  const int data_block = 2 + param_blocks;  // header is block 1, parameters start at block 2

  std::string header;
  header += '\x02';
  header += '\x50';
  enc.i16(header, points);
  enc.i16(header, analog_words);
  enc.i16(header, spec.first_frame);
  enc.i16(header, spec.first_frame + frames - 1);
  enc.i16(header, 0);
  enc.f32(header, signed_scale);
  enc.i16(header, data_block);
  enc.i16(header, channels > 0 ? spec.analog_ratio : spec.analog_per_frame);
  enc.f32(header, spec.rate_hz);
  pad_to_block(header);
  if (!spec.header_events.empty()) {
    std::string block;
    enc.i16(block, 12345);  // word 150: 4-character labels
    enc.i16(block, static_cast<int>(spec.header_events.size()));
    enc.i16(block, 0);
    for (size_t i = 0; i < 18; ++i) enc.f32(block, i < spec.header_events.size() ? spec.header_events[i].first : 0.0);
    for (size_t i = 0; i < 18; ++i) block += i < spec.header_events.size() ? '\x01' : '\0';
    enc.i16(block, 0);
    for (size_t i = 0; i < 18; ++i) {
      const std::string label = i < spec.header_events.size() ? spec.header_events[i].second : "";
      block += label.substr(0, 4) + std::string(4 - std::min<size_t>(4, label.size()), ' ');
    }
    header.replace(298, block.size(), block);
  }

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
    for (int a = 0; a < analog_words; ++a) {
      const double v = channels > 0 ? spec.analog_raw(f * spec.analog_ratio + a / channels, a % channels) : 0.0;
      if (spec.float_storage) enc.f32(data, v);
      else enc.i16(data, static_cast<int>(std::lround(v)));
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

std::string c3d_labels_body(const std::vector<std::string>& labels) {
  size_t width = 1;
  for (const auto& l : labels) width = std::max(width, l.size());
  std::string value;
  for (const auto& l : labels) value += l + std::string(width - l.size(), ' ');
  return c3d_parameter_body(-1, {static_cast<int>(width), static_cast<int>(labels.size())}, value);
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

size_t c3d_parameter_offset(const std::string& file, const std::string& name, const std::string& group) {
  const std::string key = std::string(1, static_cast<char>(name.size())) + static_cast<char>(group_id(group)) + name;
  const size_t at = file.find(key, 512);
  if (at == std::string::npos) throw std::runtime_error("no parameter " + name);
  return at + key.size() + 2;
}

}  // namespace motionkit::test
