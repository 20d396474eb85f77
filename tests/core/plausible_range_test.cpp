#include "core/plausible_range.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>

#include "core/error.h"

namespace metrack {
namespace {

TEST(PlausibleRange, EveryRowIsAnIntervalWithAUniqueKeyAndAReason) {
  std::set<std::string_view> keys;
  for (const PlausibleRange& r : plausible_ranges()) {
    EXPECT_TRUE(keys.insert(r.key).second) << r.key;
    EXPECT_LT(r.min, r.max) << r.key;
    EXPECT_FALSE(r.why.empty()) << r.key;
  }
}

TEST(PlausibleRange, BoundsAreClosedUnlessMarkedAndNonFiniteIsOutside) {
  const PlausibleRange closed{"a", "Hz", 1.0, 2.0, false, "x"};
  const PlausibleRange open{"b", "m", 0.0, 2.0, true, "x"};
  EXPECT_TRUE(in_range(closed, 1.0));
  EXPECT_TRUE(in_range(closed, 2.0));
  EXPECT_FALSE(in_range(closed, std::nextafter(1.0, 0.0)));
  EXPECT_FALSE(in_range(closed, std::nextafter(2.0, 3.0)));
  EXPECT_FALSE(in_range(open, 0.0));
  EXPECT_TRUE(in_range(open, 4.9e-324));
  EXPECT_FALSE(in_range(closed, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(in_range(closed, std::numeric_limits<double>::infinity()));
  EXPECT_EQ(describe_range(closed), "[1, 2] Hz");
  EXPECT_EQ(describe_range(open), "(0, 2] m");
}

TEST(PlausibleRange, ARefusalNamesWhereTheValueAndTheRange) {
  try {
    check_range(range::kBandwidthHz, 1e-300, "rig.json: sensors[0].elements[1].bandwidth_hz");
    FAIL() << "1e-300 Hz accepted";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("rig.json: sensors[0].elements[1].bandwidth_hz: 1e-300"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("[0.01, 20000] Hz"), std::string::npos) << msg;
  }
  EXPECT_EQ(check_range(range::kBandwidthHz, 5.0, "x"), 5.0);
}

TEST(PlausibleRange, TheSimulatedRigsValuesAreInside) {
  // The defaults every example and test starts from (core/sim/hardware.cpp's
  // Table A1 elements at 7.3-7.8 kHz, a 48 kHz interface) must not be refused.
  EXPECT_TRUE(in_range(range::kSampleRateHz, 48000.0));
  EXPECT_TRUE(in_range(range::kFrameSize, 512.0));
  EXPECT_TRUE(in_range(range::kCarrierFrequencyHz, 7425.0));
  EXPECT_TRUE(in_range(range::kCoilMomentPerAmpereM2, 0.021));
  EXPECT_TRUE(in_range(range::kShuntOhm, 0.1));
  EXPECT_TRUE(in_range(range::kFullScaleV, 1.0));
}

// docs/user/formats/formats.md quotes the table: every row, with the range as
// describe_range prints it, in a line "| `key` | range | ...".
TEST(PlausibleRange, TheFormatsDocumentListsEveryRowWithItsRange) {
  std::ifstream in(METRACK_FORMATS_DOC);
  ASSERT_TRUE(in) << METRACK_FORMATS_DOC;
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  ASSERT_NE(doc.find("## Plausible ranges"), std::string::npos);
  for (const PlausibleRange& r : plausible_ranges()) {
    const std::string row = "| `" + std::string(r.key) + "` | " + describe_range(r) + " |";
    EXPECT_NE(doc.find(row), std::string::npos) << "missing or different: " << row;
  }
}

}  // namespace
}  // namespace metrack
