// Shards: a fixed, contiguous split of a job's batches, and `--shard I/N`.
#include "core/shard.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>

namespace {

TEST(Shard, RangesTileTheBatchesInOrder) {
  for (std::uint64_t batches : {0u, 1u, 2u, 5u, 100u, 1001u})
    for (std::uint64_t n : {1u, 2u, 3u, 7u, 64u}) {
      std::uint64_t at = 0, smallest = UINT64_MAX, largest = 0;
      for (std::uint64_t i = 0; i < n; ++i) {
        strata::Shard s{i, n};
        EXPECT_EQ(s.first_batch(batches), at);
        at = s.end_batch(batches);
        const std::uint64_t size = s.end_batch(batches) - s.first_batch(batches);
        smallest = std::min(smallest, size);
        largest = std::max(largest, size);
      }
      EXPECT_EQ(at, batches);
      EXPECT_LE(largest - smallest, 1u) << batches << " batches in " << n << " shards";
    }
}

TEST(Shard, ParsesIOfN) {
  std::string why;
  auto s = strata::parse_shard("2/5", &why);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 2u);
  EXPECT_EQ(s->count, 5u);
  EXPECT_EQ(s->str(), "2/5");
  for (const char* bad : {"5/5", "1/0", "-1/3", "1", "a/b", "1/2/3", ""})
    EXPECT_FALSE(strata::parse_shard(bad, &why)) << bad;
}

}  // namespace

namespace {

TEST(Shard, MessagesSayWhatIsWrong) {
  std::string why;
  EXPECT_FALSE(strata::parse_shard("0/1000000000", &why));
  EXPECT_NE(why.find("the count N must be a whole number from 1 to 1000000"), std::string::npos)
      << why;
  EXPECT_TRUE(strata::parse_shard("999999/1000000", &why));
  EXPECT_FALSE(strata::parse_shard("1000000/1000001", &why));
  EXPECT_NE(why.find("from 1 to 1000000"), std::string::npos) << why;
  EXPECT_FALSE(strata::parse_shard("4/4", &why));
  EXPECT_NE(why.find("the index I must be a whole number from 0 to N-1 = 3, got '4'"),
            std::string::npos)
      << why;
  EXPECT_FALSE(strata::parse_shard("1/0", &why));
  EXPECT_NE(why.find("at least 1"), std::string::npos) << why;
  EXPECT_FALSE(strata::parse_shard("3", &why));
  EXPECT_NE(why.find("is not I/N"), std::string::npos) << why;
  EXPECT_FALSE(strata::parse_shard(std::string(30000, '1') + "/2", &why));
  EXPECT_LT(why.size(), 300u) << "a long value is cut short in the message";
}

}  // namespace
