#include "trial_list.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "figures.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/json.hpp"
#include "motionkit/report/html.hpp"
#include "motionkit/report/plot.hpp"

namespace motionkit::report {

// Z85 (ZeroMQ RFC 32): 4 bytes as 5 of these characters, none of them a quote or a backslash.
constexpr char kZ85[] = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";

namespace {

using Key = std::pair<std::string, std::string>;  // subject, trial

struct Point {
  long x, y;  // tenths of a pixel, on the half-pixel grid
};

// "M x y L x y … [Z]" (or "x,y") with one-decimal numbers into points; false for any other form.
bool parse_path(const std::string& d, std::vector<Point>& points, bool& closed) {
  points.clear();
  closed = false;
  size_t i = 0;
  auto number = [&](long& out) {
    const char* begin = d.c_str() + i;
    double v = 0;
    const auto [end, ec] = std::from_chars(begin, d.c_str() + d.size(), v);
    if (ec != std::errc() || !std::isfinite(v)) return false;
    i += static_cast<size_t>(end - begin);
    out = 5 * std::lround(v * 2);  // to the nearest half pixel, in tenths
    return true;
  };
  while (i < d.size()) {
    const char command = d[i];
    if (command == 'Z' && i + 1 == d.size() && !points.empty()) {
      closed = true;
      return true;
    }
    if ((command != 'M' || !points.empty()) && (command != 'L' || points.empty())) return false;
    ++i;
    Point p{};
    if (!number(p.x) || i >= d.size() || (d[i] != ',' && d[i] != ' ')) return false;
    ++i;
    if (!number(p.y)) return false;
    points.push_back(p);
  }
  return !points.empty();
}

// Distance², in tenths², of p from the segment a–b.
double distance2(const Point& p, const Point& a, const Point& b) {
  const double dx = static_cast<double>(b.x - a.x), dy = static_cast<double>(b.y - a.y);
  const double px = static_cast<double>(p.x - a.x), py = static_cast<double>(p.y - a.y);
  const double length2 = dx * dx + dy * dy;
  double t = length2 > 0 ? (px * dx + py * dy) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = px - t * dx, ey = py - t * dy;
  return ex * ex + ey * ey;
}

// Ramer–Douglas–Peucker: the points kept so that none dropped is further than `tolerance`
// (tenths) from the kept line; iterative, so a long path does not recurse deeply.
std::vector<Point> simplify(const std::vector<Point>& points, double tolerance) {
  if (points.size() < 3) return points;
  std::vector<char> keep(points.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<size_t, size_t>> stack = {{0, points.size() - 1}};
  const double limit = tolerance * tolerance;
  while (!stack.empty()) {
    const auto [first, last] = stack.back();
    stack.pop_back();
    double worst = -1;
    size_t at = first;
    for (size_t k = first + 1; k < last; ++k) {
      const double e = distance2(points[k], points[first], points[last]);
      if (e > worst) {
        worst = e;
        at = k;
      }
    }
    if (worst > limit) {
      keep[at] = 1;
      stack.emplace_back(first, at);
      stack.emplace_back(at, last);
    }
  }
  std::vector<Point> out;
  for (size_t k = 0; k < points.size(); ++k) {
    if (keep[k]) out.push_back(points[k]);
  }
  return out;
}

// A number of tenths in the shortest SVG form: 12 → "1.2", −5 → "-.5", 30 → "3".
std::string tenths(long v) {
  std::string out = v < 0 ? "-" : "";
  const long a = std::labs(v);
  if (a >= 10 || a == 0) out += std::to_string(a / 10);
  if (a % 10) out += "." + std::to_string(a % 10);
  return out;
}

std::string relative_path(const std::vector<Point>& points, bool closed) {
  std::string d = "M" + tenths(points[0].x) + "," + tenths(points[0].y);
  if (points.size() > 1) d += "l";
  for (size_t k = 1; k < points.size(); ++k) {
    const std::string dx = tenths(points[k].x - points[k - 1].x), dy = tenths(points[k].y - points[k - 1].y);
    if (k > 1 && dx.front() != '-') d += ' ';
    d += dx;
    if (dy.front() != '-') d += ',';
    d += dy;
  }
  return closed ? d + "Z" : d;
}

std::string units_per_second(const std::string& unit) { return unit + "/s"; }

// A count for the list: the integer, "–" when unknown.
std::string count(double value) { return std::isfinite(value) ? std::to_string(std::llround(value)) : "–"; }

}  // namespace

std::map<std::string, std::vector<TrialRow>> trial_rows(const StudyData& study, const Table& trials) {
  std::map<Key, TrialRow> rows;
  for (const auto& [subject, refs] : study.trials_of) {
    for (const auto& ref : refs) rows[{subject, ref.trial}].trial = ref.trial;
  }
  // /summary/movements: counts, durations and peak speeds per trial.
  std::map<Key, std::vector<double>> durations;
  std::map<Key, double> counted;
  {
    const auto subject = strings_or_empty(study.movements, "subject"), trial = strings_or_empty(study.movements, "trial");
    const auto duration = numbers_or_nan(study.movements, "duration"), peak = numbers_or_nan(study.movements, "peak_speed");
    for (size_t i = 0; i < study.movements.rows(); ++i) {
      const auto row = rows.find({subject[i], trial[i]});
      if (row == rows.end()) continue;
      counted[row->first] += 1;
      durations[row->first].push_back(duration[i]);
      if (std::isfinite(peak[i]) && !(peak[i] <= row->second.peak_speed)) row->second.peak_speed = peak[i];
    }
  }
  for (auto& [key, row] : rows) {
    const auto d = durations.find(key);
    if (d != durations.end()) row.movement_duration = quantile(d->second, 0.5);
    const auto c = counted.find(key);
    row.movements = c != counted.end() ? c->second : 0.0;
  }
  // /summary/trials: samples, and the movements as `run` counted them (a trial that failed
  // before segmentation has NaN there, not 0).
  if (trials.rows()) {
    const auto subject = strings_or_empty(trials, "subject"), trial = strings_or_empty(trials, "trial");
    const auto samples = numbers_or_nan(trials, "samples"), movements = numbers_or_nan(trials, "movements");
    for (size_t i = 0; i < trials.rows(); ++i) {
      const auto row = rows.find({subject[i], trial[i]});
      if (row == rows.end()) continue;
      row->second.samples = samples[i];
      row->second.movements = movements[i];
    }
  }
  {
    const Table& f = study.failures;
    const auto subject = strings_or_empty(f, "subject"), trial = strings_or_empty(f, "trial"),
               stage = strings_or_empty(f, "stage"), message = strings_or_empty(f, "message");
    for (size_t i = 0; i < f.rows(); ++i) {
      const auto row = rows.find({subject[i], trial[i]});
      if (row != rows.end()) row->second.failures.push_back(stage[i] + ": " + message[i]);
    }
  }
  std::map<std::string, std::vector<TrialRow>> out;
  for (const auto& [subject, refs] : study.trials_of) {
    auto& list = out[subject];
    for (const auto& ref : refs) list.push_back(rows.at({subject, ref.trial}));
  }
  return out;
}

std::string chunk_file_name(const std::string& page, size_t chunk) {
  const std::string stem = page.size() > 5 && page.compare(page.size() - 5, 5, ".html") == 0
                               ? page.substr(0, page.size() - 5)
                               : page;
  char number[32];
  std::snprintf(number, sizeof number, "%04zu", chunk);
  return stem + ".trials-" + number + ".js";
}

std::string chunk_script(const std::string& file_name, const std::vector<std::string>& fragments) {
  std::string json = "[";
  for (size_t i = 0; i < fragments.size(); ++i) json += (i ? "," : "") + json_quote(fragments[i]);
  json += "]";
  return "motionkitTrials(" + json_quote(file_name) + ",\"" + deflate_z85(json) + "\");\n";
}

std::string trial_list_header(const std::string& unit) {
  return "<div class=\"trial-head\"><span>#</span><span>trial</span><span>samples</span><span>duration (s)</span>"
         "<span>movements</span><span>median movement (s)</span><span>peak speed (" +
         escape_xml(units_per_second(unit)) + ")</span><span>failures</span></div>\n";
}

std::string trial_details(size_t number, const TrialRow& row, const std::string& id, const std::string& figures,
                          const std::string& chunk, size_t slot) {
  std::string out = "<details class=\"trial\" data-trial=\"" + escape_xml(id) + "\"";
  if (figures.empty()) {
    out += " data-chunk=\"" + escape_xml(chunk) + "\" data-slot=\"" + std::to_string(slot) + "\"";
  } else {
    out += " open";
  }
  std::string failures;
  for (const auto& f : row.failures) failures += (failures.empty() ? "" : "; ") + f;
  // The spans' columns are set by their place (the stylesheet's .trial-head and summary rules).
  out += "><summary><span>" + std::to_string(number) + "</span><span title=\"" + escape_xml(row.trial) + "\">" +
         escape_xml(row.trial) + "</span><span>" + count(row.samples) + "</span><span>" + cell(row.duration) +
         "</span><span>" + count(row.movements) + "</span><span>" + cell(row.movement_duration) + "</span><span>" +
         cell(row.peak_speed) + "</span><span>" + escape_xml(failures.empty() ? "–" : failures) +
         "</span></summary><div class=\"trial-figures\">" + figures + "</div></details>\n";
  return out;
}

std::string trial_list_script() {
  // A chunk script calls motionkitTrials(name, data) once loaded; its figures are inflated
  // (DecompressionStream, in every current browser) on the first opening of one of its trials.
  return R"(<script>
(function () {
  var chunks = {}, waiting = {};
  function say(d, text) { d.querySelector('.trial-figures').innerHTML = '<p class="note missing">' + text + '</p>'; }
  var Z85 = '0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#', value = [];
  for (var i = 0; i < 85; i++) value[Z85.charCodeAt(i)] = i;
  function z85(text) {  // "<pad>" + Z85 of the bytes and <pad> zeros
    var n = (text.length - 1) / 5 * 4, out = new Uint8Array(n);
    for (var i = 1, o = 0; i < text.length; i += 5) {
      var v = 0;
      for (var k = 0; k < 5; k++) v = v * 85 + value[text.charCodeAt(i + k)];
      out[o++] = v >>> 24; out[o++] = v >>> 16 & 255; out[o++] = v >>> 8 & 255; out[o++] = v & 255;
    }
    return out.subarray(0, n - +text[0]);
  }
  function inflate(data) {
    var bytes = z85(data);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
    return new Response(stream).text().then(JSON.parse);
  }
  function draw(d) {
    var name = d.dataset.chunk;
    if (typeof chunks[name] === 'string') chunks[name] = inflate(chunks[name]);
    chunks[name].then(function (list) {
      d.querySelector('.trial-figures').innerHTML = list[+d.dataset.slot];
      d.dataset.drawn = '1';
    }, function (e) { say(d, 'The figures of this trial could not be unpacked: ' + e); });
  }
  window.motionkitTrials = function (name, data) {
    chunks[name] = data;
    (waiting[name] || []).forEach(draw);
    delete waiting[name];
  };
  document.addEventListener('toggle', function (e) {
    var d = e.target;
    if (!d.open || !d.dataset || !d.dataset.chunk || d.dataset.requested) return;
    d.dataset.requested = '1';
    if (!('DecompressionStream' in window)) { say(d, 'This browser cannot unpack the figures (no DecompressionStream).'); return; }
    var name = d.dataset.chunk;
    if (name in chunks) { draw(d); return; }
    if (!waiting[name]) {
      waiting[name] = [];
      var s = document.createElement('script');
      s.src = name;
      s.onerror = function () {  // said to every trial waiting; a later opening tries again
        (waiting[name] || []).forEach(function (w) { say(w, 'Missing file: ' + name); delete w.dataset.requested; });
        delete waiting[name];
        s.remove();
      };
      document.head.appendChild(s);
    }
    waiting[name].push(d);
    say(d, 'Drawing…');
  }, true);
})();
</script>
)";
}

std::string compact_paths(const std::string& html, double tolerance) {
  // Points are put on the half-pixel grid (≤ 0.35 px away) and then simplified.
  std::string out;
  out.reserve(html.size());
  std::vector<Point> points;
  size_t at = 0;
  for (;;) {
    const size_t start = html.find(" d=\"", at);
    if (start == std::string::npos) break;
    const size_t begin = start + 4, end = html.find('"', begin);
    if (end == std::string::npos) break;
    out.append(html, at, begin - at);
    const std::string d = html.substr(begin, end - begin);
    bool closed = false;
    if (parse_path(d, points, closed)) {
      out += relative_path(simplify(points, tolerance * 10), closed);
    } else {
      out += d;
    }
    at = end;
  }
  out.append(html, at, std::string::npos);
  return out;
}

std::string deflate_z85(const std::string& bytes) {
  uLongf size = compressBound(static_cast<uLong>(bytes.size()));
  std::string packed(size, '\0');
  const int status = compress2(reinterpret_cast<Bytef*>(packed.data()), &size,
                               reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uLong>(bytes.size()), 6);
  if (status != Z_OK) throw Error("internal: zlib compress2 failed (" + std::to_string(status) + ")");
  packed.resize(size);
  const size_t pad = (4 - packed.size() % 4) % 4;
  packed.append(pad, '\0');
  std::string out = std::to_string(pad);
  out.reserve(1 + packed.size() / 4 * 5);
  char group[5];
  for (size_t i = 0; i < packed.size(); i += 4) {
    std::uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(packed[i + k]);  // big-endian
    for (int k = 4; k >= 0; --k) {
      group[k] = kZ85[v % 85];
      v /= 85;
    }
    out.append(group, 5);
  }
  return out;
}

}  // namespace motionkit::report
