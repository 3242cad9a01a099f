// The campaign's clumps keep the shape descriptors that define their series (issue 19): at the
// decomposition settings cases/paper/manifest.json records (the ones the campaign's assemblies are
// built with), every clump of the 16-grain library in each series has Wadell roundness, angularity
// and convexity within 10 % (relative) of its outline's, and so does the series' mean roundness.
// Why the test exists: the greedy area cover at fidelity 0.02 made the high-angular clumps about as
// round as the medium outlines (mean roundness 0.448 against 0.147), which erased the shape effect
// the paper measures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "shapes/decompose.hpp"
#include "shapes/shape_library.hpp"

using namespace clump2d;

namespace {

std::filesystem::path source_dir() { return std::filesystem::path(CLUMP2D_SOURCE_DIR); }

struct CampaignDecomposition {
  std::filesystem::path library;
  DecompositionOptions options;
};

CampaignDecomposition campaign_settings() {
  std::ifstream in(source_dir() / "cases/paper/manifest.json");
  nlohmann::json manifest = nlohmann::json::parse(in);
  const nlohmann::json& s = manifest.at("shape_decompose");
  CampaignDecomposition c;
  c.library = source_dir() / s.at("library").get<std::string>();
  c.options.method = s.at("method").get<std::string>();
  c.options.tolerance = s.at("fidelity").get<double>();
  c.options.min_radius = s.at("min_radius").get<double>();
  return c;
}

}  // namespace

TEST(ShapesCampaign, ClumpsKeepTheirOutlinesRoundness) {
  const double kRelativeTolerance = 0.10;
  const CampaignDecomposition campaign = campaign_settings();
  for (const std::string& series : kSeries) {
    double outline_sum = 0.0, clump_sum = 0.0;
    for (int i = 0; i < kLibraryTypes; ++i) {
      const std::string file = library_file(i, series);
      Outline o = read_outline(campaign.library / file);
      const DecompositionReport r = decompose_outline(o.vertices, campaign.options).report;
      outline_sum += r.outline.roundness;
      clump_sum += r.clump.roundness;
      EXPECT_LE(std::abs(r.clump.roundness - r.outline.roundness), kRelativeTolerance * r.outline.roundness)
          << file << ": clump roundness " << r.clump.roundness << ", outline " << r.outline.roundness;
      EXPECT_LE(r.descriptor_error, kRelativeTolerance)
          << file << ": angularity " << r.clump.angularity << " vs " << r.outline.angularity << ", convexity "
          << r.clump.convexity << " vs " << r.outline.convexity;
      EXPECT_TRUE(r.tolerance_met) << file << ": Hausdorff " << r.hausdorff;
    }
    EXPECT_LE(std::abs(clump_sum - outline_sum), kRelativeTolerance * outline_sum)
        << series << ": mean clump roundness " << clump_sum / kLibraryTypes << ", outline " << outline_sum / kLibraryTypes;
  }
}
