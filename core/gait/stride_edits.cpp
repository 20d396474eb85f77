#include "core/gait/stride_edits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace metrack::gait {

namespace {

std::string seconds(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f s", t);
  return buf;
}

// Index of the event nearest t within match_s, or -1.
std::ptrdiff_t nearest(const std::vector<double>& ev, double t, double match_s) {
  std::ptrdiff_t best = -1;
  double best_d = match_s;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    const double d = std::abs(ev[i] - t);
    if (d <= best_d) {
      best = static_cast<std::ptrdiff_t>(i);
      best_d = d;
    }
  }
  return best;
}

void insert_sorted(std::vector<double>& ev, double t) {
  ev.insert(std::upper_bound(ev.begin(), ev.end(), t), t);
}

}  // namespace

const char* to_string(StrideEditKind kind) {
  switch (kind) {
    case StrideEditKind::kAdd:
      return "add";
    case StrideEditKind::kDelete:
      return "delete";
    case StrideEditKind::kMove:
      return "move";
  }
  return "?";
}

StrideEditKind stride_edit_kind_from_string(const std::string& word) {
  for (StrideEditKind k : {StrideEditKind::kAdd, StrideEditKind::kDelete, StrideEditKind::kMove})
    if (word == to_string(k)) return k;
  throw Error("stride event edit \"" + word + "\" is none of add, delete, move");
}

void check_stride_edit(const StrideEdit& edit, double start_s, double end_s) {
  const auto check = [&](double t, const char* what) {
    if (!std::isfinite(t))
      throw Error(std::string("stride event edit: the ") + what + " is not a number of seconds");
    if (t < start_s || t > end_s)
      throw Error(std::string("stride event edit: the ") + what + " " + seconds(t) +
                  " is outside the session (" + seconds(start_s) + " to " + seconds(end_s) + ")");
  };
  check(edit.time_s, edit.kind == StrideEditKind::kMove ? "event's time" : "time");
  if (edit.kind == StrideEditKind::kMove) check(edit.to_s, "new time");
}

EditedEvents apply_stride_edits(std::span<const double> detected_s,
                                std::span<const StrideEdit> edits, double start_s, double end_s,
                                const std::string& leg, double match_s) {
  EditedEvents out;
  out.time_s.assign(detected_s.begin(), detected_s.end());
  std::sort(out.time_s.begin(), out.time_s.end());
  const auto inside = [&](double t) { return std::isfinite(t) && t >= start_s && t <= end_s; };
  const auto refuse = [&](const StrideEdit& e, const std::string& why) {
    std::string what = std::string(to_string(e.kind)) + " " + leg + " event at " + seconds(e.time_s);
    if (e.kind == StrideEditKind::kMove) what += " to " + seconds(e.to_s);
    out.not_applied.push_back(what + ": " + why);
  };
  const auto add = [&](const StrideEdit& e, double t) {
    const std::ptrdiff_t clash = nearest(out.time_s, t, match_s);
    if (clash >= 0) {
      refuse(e, "within " + seconds(match_s) + " of the event at " +
                    seconds(out.time_s[static_cast<std::size_t>(clash)]));
      return false;
    }
    insert_sorted(out.time_s, t);
    return true;
  };
  for (const StrideEdit& e : edits) {
    const bool from_in = inside(e.time_s);
    const bool to_in = e.kind == StrideEditKind::kMove && inside(e.to_s);
    if (e.kind == StrideEditKind::kAdd) {
      if (from_in && add(e, e.time_s)) ++out.added;
      continue;
    }
    std::ptrdiff_t i = -1;
    if (from_in) {
      i = nearest(out.time_s, e.time_s, match_s);
      if (i < 0) {
        refuse(e, "no event within " + seconds(match_s));
        continue;
      }
    }
    if (e.kind == StrideEditKind::kDelete || !to_in) {
      if (i < 0) continue;  // outside the part analysed
      out.time_s.erase(out.time_s.begin() + i);
      ++out.deleted;
      continue;
    }
    // A move whose target lies in the part analysed.
    const double old_t = i >= 0 ? out.time_s[static_cast<std::size_t>(i)] : 0.0;
    if (i >= 0) out.time_s.erase(out.time_s.begin() + i);
    if (!add(e, e.to_s)) {
      if (i >= 0) insert_sorted(out.time_s, old_t);  // the event stays where it was
      continue;
    }
    if (i >= 0)
      ++out.moved;
    else
      ++out.added;
  }
  return out;
}

}  // namespace metrack::gait
