#include "io/normative_band.h"

#include <algorithm>
#include <span>
#include <utility>

#include "core/error.h"
#include "core/plausible_range.h"
#include "io/input_file.h"
#include "io/json_reader.h"

namespace metrack::io {

// The files of resources/normative/, compiled in (cmake/metrack_embed_files.cmake
// writes the definition): {name without .json, text}.
struct EmbeddedFile {
  const char* name;
  const char* text;
};
std::span<const EmbeddedFile> normative_band_files();

namespace {

using nlohmann::json;

constexpr char kFormat[] = "metrack-normative-band/1";

// The parameters a band may hold: the gait report's (GaitReport::symmetry)
// names and units that have a plausible range of their own.
struct KnownParameter {
  const char* name;
  const char* unit;
  const PlausibleRange& range;
};
const KnownParameter kParameters[] = {
    {"stride time", "s", range::kStrideTimeS},
    {"step time", "s", range::kStrideTimeS},
    {"cadence", "steps/min", range::kCadenceStepsPerMin},
    {"stride time CV", "%", range::kStrideTimeCvPercent},
};
struct KnownCurve {
  const char* name;
  const char* unit;
  const PlausibleRange& range;
};
const KnownCurve kCurves[] = {{"knee flexion", "deg", range::kKneeFlexionDeg}};

gait::BandSource parse_source(const JsonReader& r, const json& obj, const std::string& path) {
  const std::string p = JsonReader::join(path, "source");
  const json& s = r.object(obj, path, "source");
  gait::BandSource out;
  out.citation = r.text(s, p, "citation");
  out.population = r.text(s, p, "population");
  out.speed = r.text(s, p, "speed");
  out.data_file = r.text(s, p, "data_file");
  out.derivation = r.text_or(s, p, "derivation");
  for (const auto& [key, value] : {std::pair{"citation", &out.citation},
                                   {"population", &out.population},
                                   {"speed", &out.speed},
                                   {"data_file", &out.data_file}})
    if (value->find_first_not_of(" \t\n") == std::string::npos)
      r.fail(JsonReader::join(p, key), "empty: every band states where its numbers come from");
  return out;
}

const PlausibleRange& parameter_range(const JsonReader& r, const std::string& path,
                                      const std::string& name, const std::string& unit) {
  for (const KnownParameter& k : kParameters)
    if (name == k.name && unit == k.unit) return k.range;
  std::string known;
  for (const KnownParameter& k : kParameters)
    known += std::string(known.empty() ? "" : ", ") + "\"" + k.name + "\" (" + k.unit + ")";
  r.fail(path, "\"" + name + "\" in \"" + unit + "\" is no gait parameter a band may hold (" +
                   known + ")");
}

std::vector<double> numbers(const JsonReader& r, const json& obj, const std::string& path,
                            const char* key) {
  const json& a = r.array(obj, path, key);
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i)
    out.push_back(r.number_at(a, JsonReader::join(path, key), i));
  return out;
}

void parse_parameters(const JsonReader& r, const json& doc, BandFile& out) {
  const json& list = r.array(doc, "", "parameters");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = JsonReader::index("parameters", i);
    const json& e = list[i];
    if (!e.is_object()) r.fail(path, "expected an object");
    gait::ParameterBand b;
    b.parameter = r.text(e, path, "parameter");
    b.unit = r.text(e, path, "unit");
    const PlausibleRange& range = parameter_range(r, path, b.parameter, b.unit);
    if (out.band.parameter(b.parameter, b.unit))
      r.fail(path, "\"" + b.parameter + "\" has a band already");
    b.mean = check_range(range, r.number(e, path, "mean"),
                         r.origin() + ": " + JsonReader::join(path, "mean"));
    b.sd = r.number(e, path, "sd");
    if (!(b.sd >= 0.0) || !in_range(range, b.mean + b.sd) || !in_range(range, b.mean - b.sd))
      r.fail(JsonReader::join(path, "sd"), "mean +- sd must stay within the plausible range of " +
                                               std::string(range.key) + ", " +
                                               describe_range(range) + ", with sd >= 0");
    b.source = parse_source(r, e, path);
    if (r.has(e, path, "mdc")) {
      const std::string mp = JsonReader::join(path, "mdc");
      const json& m = r.object(e, path, "mdc");
      ParameterMdc mdc{b.parameter, b.unit, r.number(m, mp, "value"), parse_source(r, m, mp)};
      if (!(mdc.value > 0.0)) r.fail(JsonReader::join(mp, "value"), "an MDC must be positive");
      out.mdc.push_back(std::move(mdc));
    }
    out.band.parameters.push_back(std::move(b));
  }
}

void parse_curves(const JsonReader& r, const json& doc, BandFile& out) {
  const json& list = r.array(doc, "", "curves");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = JsonReader::index("curves", i);
    const json& e = list[i];
    if (!e.is_object()) r.fail(path, "expected an object");
    gait::CurveBand c;
    c.curve = r.text(e, path, "curve");
    c.unit = r.text(e, path, "unit");
    const KnownCurve* known = nullptr;
    for (const KnownCurve& k : kCurves)
      if (c.curve == k.name && c.unit == k.unit) known = &k;
    if (!known) r.fail(path, "\"" + c.curve + "\" in \"" + c.unit + "\" is no curve a band may "
                             "hold (\"knee flexion\" in \"deg\")");
    if (out.band.curve(c.curve)) r.fail(path, "\"" + c.curve + "\" has a band already");
    const std::vector<double> percent = numbers(r, e, path, "percent");
    const std::vector<double> mean = numbers(r, e, path, "mean");
    const std::vector<double> sd = numbers(r, e, path, "sd");
    if (mean.size() != percent.size() || sd.size() != percent.size())
      r.fail(path, std::to_string(percent.size()) + " percent points, " +
                       std::to_string(mean.size()) + " means and " + std::to_string(sd.size()) +
                       " SDs: one of each per point");
    for (std::size_t k = 0; k < mean.size(); ++k) {
      check_range(known->range, mean[k],
                  r.origin() + ": " + JsonReader::index(JsonReader::join(path, "mean"), k));
      if (!(sd[k] >= 0.0) || !in_range(known->range, mean[k] + sd[k]))
        r.fail(JsonReader::index(JsonReader::join(path, "sd"), k),
               "an SD must be >= 0 and keep mean + sd within " + describe_range(known->range));
    }
    try {
      c.mean = gait::resample_to_curve_points(percent, mean);
      c.sd = gait::resample_to_curve_points(percent, sd);
    } catch (const Error& err) {
      r.fail(JsonReader::join(path, "percent"), err.what());
    }
    c.source = parse_source(r, e, path);
    out.band.curves.push_back(std::move(c));
  }
}

const EmbeddedFile* builtin(const std::string& name) {
  for (const EmbeddedFile& f : normative_band_files())
    if (name == f.name) return &f;
  return nullptr;
}

BandFile parse(const std::string& text, const std::string& origin, bool may_include) {
  const JsonReader r(origin);
  const json doc = parse_json_text(text, origin);
  if (!doc.is_object()) r.fail("", "a band file is a JSON object");
  const std::string format = r.text(doc, "", "format");
  if (format != kFormat) r.fail("format", "\"" + format + "\", expected \"" + kFormat + "\"");
  BandFile out;
  out.band.name = r.text(doc, "", "name");
  out.band.title = r.text(doc, "", "title");
  if (out.band.name.empty()) r.fail("name", "empty");
  if (r.has(doc, "", "include")) {
    if (!may_include) r.fail("include", "an included band may not include again");
    const json& list = r.array(doc, "", "include");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = JsonReader::index("include", i);
      if (!list[i].is_string()) r.fail(path, "expected the name of a built-in band");
      const std::string name = list[i].get<std::string>();
      const EmbeddedFile* f = builtin(name);
      if (!f) r.fail(path, "\"" + name + "\" is no built-in band");
      const BandFile part = parse(f->text, std::string(f->name) + ".json (built in)", false);
      for (const gait::ParameterBand& p : part.band.parameters) {
        if (out.band.parameter(p.parameter, p.unit))
          r.fail(path, "\"" + p.parameter + "\" has a band already");
        out.band.parameters.push_back(p);
      }
      for (const gait::CurveBand& c : part.band.curves) {
        if (out.band.curve(c.curve)) r.fail(path, "\"" + c.curve + "\" has a band already");
        out.band.curves.push_back(c);
      }
      out.mdc.insert(out.mdc.end(), part.mdc.begin(), part.mdc.end());
    }
    return out;
  }
  parse_parameters(r, doc, out);
  parse_curves(r, doc, out);
  if (out.band.parameters.empty() && out.band.curves.empty())
    r.fail("", "the band holds no parameter and no curve");
  return out;
}

}  // namespace

BandFile parse_band_file(const std::string& text, const std::string& origin) {
  return parse(text, origin, true);
}

std::vector<std::string> builtin_band_names() {
  std::vector<std::string> out;
  for (const EmbeddedFile& f : normative_band_files()) out.emplace_back(f.name);
  std::sort(out.begin(), out.end());
  return out;
}

BandFile load_band(const std::string& name_or_path) {
  if (const EmbeddedFile* f = builtin(name_or_path)) {
    BandFile b = parse_band_file(f->text, std::string(f->name) + ".json (built in)");
    if (b.band.name != name_or_path)
      throw Error(name_or_path + ".json (built in): its name is \"" + b.band.name + "\"");
    return b;
  }
  const bool is_path = name_or_path.size() > 5 &&
                       name_or_path.compare(name_or_path.size() - 5, 5, ".json") == 0;
  if (!is_path) {
    std::string names;
    for (const std::string& n : builtin_band_names()) names += (names.empty() ? "" : ", ") + n;
    throw Error("normative band \"" + name_or_path + "\": no built-in band of that name (" +
                names + "), and no .json file");
  }
  return parse_band_file(read_text_input(name_or_path, "normative band file", 1 << 20),
                         name_or_path);
}

const ParameterMdc* find_mdc(const BandFile& file, const std::string& parameter,
                             const std::string& unit) {
  for (const ParameterMdc& m : file.mdc)
    if (m.parameter == parameter && m.unit == unit) return &m;
  return nullptr;
}

}  // namespace metrack::io
