// Checkpoint files: what is written reads back to the same bits, and a
// damaged file is refused.
#include "core/checkpoint.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/exact_json.hpp"

namespace {

using namespace strata;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CheckpointFile, RoundTripsBitsAndRefusesDamage) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "strata_ck" / "x.checkpoint.json";
  Checkpoint c;
  c.name = "x";
  c.config_hash = "0123456789abcdef";
  c.shard = "1/3";
  c.next_batch = 42;
  ReducerState state;
  state.samples = {1e6, 0.1 + 0.2, 1.0 / 3.0};
  state.batches = {1e6, -0.0, 5e-324};
  state.nonfinite = 7;
  state.count = 42;
  state.nonempty = 41;
  c.reduction = nlohmann::json::array({to_json(state)});
  c.records = {BatchRecord{{{{1000, 0.5, 2.5}, 1}}}, BatchRecord{{{{999, 1e-300, 0}, 0}}}};
  c.seconds = 1.25;
  c.resumes = 2;
  write_checkpoint(path, c);
  const Checkpoint r = read_checkpoint(path);
  EXPECT_EQ(r.name, c.name);
  EXPECT_EQ(r.config_hash, c.config_hash);
  EXPECT_EQ(r.shard, c.shard);
  EXPECT_EQ(r.next_batch, 42u);
  EXPECT_EQ(r.reduction, c.reduction);
  EXPECT_EQ(to_json(reducer_state_from_json(r.reduction[0])), to_json(state));
  EXPECT_EQ(records_json(r.records), records_json(c.records));
  EXPECT_EQ(r.seconds, 1.25);
  EXPECT_EQ(r.resumes, 2u);

  std::string text = read_text(path);
  const auto at = text.find("\"next_batch\": 42");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 16, "\"next_batch\": 43");
  std::ofstream(path) << text;
  EXPECT_THROW(
      {
        try {
          read_checkpoint(path);
        } catch (const std::exception& e) {
          EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
  std::ofstream(path) << "{ not json";
  EXPECT_THROW(read_checkpoint(path), std::runtime_error);
}

}  // namespace
