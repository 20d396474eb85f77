#include "io/rig_json.h"

#include <cmath>

#include "core/error.h"
#include "core/units.h"
#include "io/input_file.h"
#include "io/json_reader.h"
#include "io/output_file.h"

namespace metrack::io {

using nlohmann::json;

namespace {
char axis(const JsonReader& r, const json& obj, const std::string& path) {
  const std::string a = r.text(obj, path, "axis");
  if (a != "x" && a != "y" && a != "z")
    r.fail(JsonReader::join(path, "axis"), "\"" + a + "\", expected x, y or z");
  return a[0];
}
}  // namespace

Rig rig_from_json(const json& doc, const std::string& origin) {
  const JsonReader r(origin);
  if (!doc.is_object()) r.fail("(document)", "expected a JSON object");
  const std::string format = r.text(doc, "", "format");
  if (format != kRigFormat) r.fail("format", "\"" + format + "\", expected \"" + kRigFormat + "\"");
  Rig rig;
  rig.rig_id = r.text_or(doc, "", "rig_id");
  rig.sample_rate_hz = r.number(doc, "", "sample_rate_hz");
  rig.frame_size = r.integer(doc, "", "frame_size");
  rig.matched_filter_length = r.integer(doc, "", "matched_filter_length");
  rig.input_full_scale_v = r.number_or(doc, "", "input_full_scale_v", 1.0);
  rig.output_full_scale_v = r.number_or(doc, "", "output_full_scale_v", 1.0);
  rig.shunt_ohm = r.number(doc, "", "shunt_ohm");
  const json& acts = r.array(doc, "", "actuators");
  for (std::size_t a = 0; a < acts.size(); ++a) {
    const std::string ap = JsonReader::index("actuators", a);
    Actuator act;
    act.name = r.text(acts[a], ap, "name");
    act.placement = r.text_or(acts[a], ap, "placement");
    act.drive_rms_v = r.number(acts[a], ap, "drive_rms_v");
    const json& coils = r.array(acts[a], ap, "coils");
    for (std::size_t j = 0; j < coils.size(); ++j) {
      const std::string cp = JsonReader::index(ap + ".coils", j);
      Coil c;
      c.axis = axis(r, coils[j], cp);
      c.frequency_hz = r.number(coils[j], cp, "frequency_hz");
      c.output_channel = r.integer(coils[j], cp, "output_channel");
      c.current_channel = r.integer(coils[j], cp, "current_channel");
      c.moment_per_ampere_m2 = r.number(coils[j], cp, "moment_per_ampere_m2");
      act.coils.push_back(c);
    }
    rig.actuators.push_back(act);
  }
  const json& sens = r.array(doc, "", "sensors");
  for (std::size_t s = 0; s < sens.size(); ++s) {
    const std::string sp = JsonReader::index("sensors", s);
    SensorNode node;
    node.name = r.text(sens[s], sp, "name");
    node.placement = r.text_or(sens[s], sp, "placement");
    node.kind = r.text_or(sens[s], sp, "kind");
    const json& els = r.array(sens[s], sp, "elements");
    for (std::size_t i = 0; i < els.size(); ++i) {
      const std::string ep = JsonReader::index(sp + ".elements", i);
      Element e;
      e.axis = axis(r, els[i], ep);
      e.input_channel = r.integer(els[i], ep, "input_channel");
      e.center_frequency_hz = r.number(els[i], ep, "center_frequency_hz");
      e.bandwidth_hz = r.number(els[i], ep, "bandwidth_hz");
      e.gain_db = r.number(els[i], ep, "gain_db");
      e.sensitivity_v_per_t = r.number(els[i], ep, "sensitivity_v_per_t");
      if (els[i].contains("carrier_phase_deg")) {
        const json& ph = r.array(els[i], ep, "carrier_phase_deg");
        std::vector<double> rad;
        for (std::size_t k = 0; k < ph.size(); ++k)
          rad.push_back(deg_to_rad(r.number_at(ph, ep + ".carrier_phase_deg", k)));
        e.carrier_phase_rad = rad;
      }
      node.elements.push_back(e);
    }
    rig.sensors.push_back(node);
  }
  rig.source_json = doc.dump();
  try {
    validate_rig(rig);
  } catch (const Error& e) {
    throw Error(origin + ": " + e.what());
  }
  return rig;
}

json rig_to_json(const Rig& rig) {
  // Start from the document the rig came from so that unknown keys survive.
  json doc = rig.source_json.empty() ? json::object() : parse_json_text(rig.source_json, "rig");
  auto object_at = [](json& arr, std::size_t i) -> json& {
    while (arr.size() <= i) arr.push_back(json::object());
    if (!arr[i].is_object()) arr[i] = json::object();
    return arr[i];
  };
  doc["format"] = kRigFormat;
  if (!rig.rig_id.empty())
    doc["rig_id"] = rig.rig_id;
  else
    doc.erase("rig_id");
  doc["sample_rate_hz"] = rig.sample_rate_hz;
  doc["frame_size"] = rig.frame_size;
  doc["matched_filter_length"] = rig.matched_filter_length;
  doc["input_full_scale_v"] = rig.input_full_scale_v;
  doc["output_full_scale_v"] = rig.output_full_scale_v;
  doc["shunt_ohm"] = rig.shunt_ohm;
  json acts =
      doc.contains("actuators") && doc["actuators"].is_array() ? doc["actuators"] : json::array();
  if (acts.size() > rig.actuators.size())
    acts.erase(acts.begin() + rig.actuators.size(), acts.end());
  for (std::size_t a = 0; a < rig.actuators.size(); ++a) {
    const Actuator& act = rig.actuators[a];
    json& ja = object_at(acts, a);
    ja["name"] = act.name;
    ja["placement"] = act.placement;
    ja["drive_rms_v"] = act.drive_rms_v;
    json coils = ja.contains("coils") && ja["coils"].is_array() ? ja["coils"] : json::array();
    if (coils.size() > act.coils.size()) coils.erase(coils.begin() + act.coils.size(), coils.end());
    for (std::size_t j = 0; j < act.coils.size(); ++j) {
      const Coil& c = act.coils[j];
      json& jc = object_at(coils, j);
      jc["axis"] = std::string(1, c.axis);
      jc["frequency_hz"] = c.frequency_hz;
      jc["output_channel"] = c.output_channel;
      jc["current_channel"] = c.current_channel;
      jc["moment_per_ampere_m2"] = c.moment_per_ampere_m2;
    }
    ja["coils"] = coils;
  }
  doc["actuators"] = acts;
  json sens = doc.contains("sensors") && doc["sensors"].is_array() ? doc["sensors"] : json::array();
  if (sens.size() > rig.sensors.size()) sens.erase(sens.begin() + rig.sensors.size(), sens.end());
  for (std::size_t s = 0; s < rig.sensors.size(); ++s) {
    const SensorNode& node = rig.sensors[s];
    json& js = object_at(sens, s);
    js["name"] = node.name;
    js["placement"] = node.placement;
    js["kind"] = node.kind;
    json els =
        js.contains("elements") && js["elements"].is_array() ? js["elements"] : json::array();
    if (els.size() > node.elements.size()) els.erase(els.begin() + node.elements.size(), els.end());
    for (std::size_t i = 0; i < node.elements.size(); ++i) {
      const Element& e = node.elements[i];
      json& je = object_at(els, i);
      je["axis"] = std::string(1, e.axis);
      je["input_channel"] = e.input_channel;
      je["center_frequency_hz"] = e.center_frequency_hz;
      je["bandwidth_hz"] = e.bandwidth_hz;
      je["gain_db"] = e.gain_db;
      je["sensitivity_v_per_t"] = e.sensitivity_v_per_t;
      if (e.carrier_phase_rad) {
        json ph = json::array();
        // Degrees with 1e-9 deg resolution: a round trip is exact to that.
        for (double p : *e.carrier_phase_rad) ph.push_back(std::round(rad_to_deg(p) * 1e9) / 1e9);
        je["carrier_phase_deg"] = ph;
      } else {
        je.erase("carrier_phase_deg");
      }
    }
    js["elements"] = els;
  }
  doc["sensors"] = sens;
  return doc;
}

Rig read_rig_file(const std::string& path, std::vector<std::string>* warnings) {
  return parse_rig(read_text_input(path, "rig file"), path, warnings);
}

Rig parse_rig(const std::string& text, const std::string& origin,
              std::vector<std::string>* warnings) {
  const json doc = parse_json_text(text, origin);
  Rig rig = rig_from_json(doc, origin);
  const auto w = validate_rig(rig);
  if (warnings)
    for (const auto& s : w) warnings->push_back(origin + ": " + s);
  return rig;
}

std::string rig_text(const Rig& rig) {
  return rig_to_json(rig).dump(2) + "\n";
}

void write_rig_file(const std::string& path, const Rig& rig, const std::vector<std::string>& inputs,
                    bool force) {
  write_text_output(path, rig_text(rig), inputs, force, FileKind::kJson, "rig file");
}

}  // namespace metrack::io
