// The selection layer answers exactly as the commit that wrote the golden file: the default
// choice of every input of the sweep box, every recipe outcome (all patterns and
// permutations) of a smaller box and every adjustment of a small box (selection_golden.h).
#include "selection_golden.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "qp/core/select/ilp.h"

namespace {

// Both ILP methods (qp/core/select/ilp.h) give the recorded answers.
void expect_golden_answers();

TEST(SelectionGolden, answers_equal_the_recorded_ones) { expect_golden_answers(); }

TEST(SelectionGolden, answers_equal_the_recorded_ones_with_glpk_for_every_program) {
  qp::set_ilp_method(qp::IlpMethod::kGlpk);
  expect_golden_answers();
  qp::set_ilp_method(qp::IlpMethod::kExact);
}

void expect_golden_answers() {
  std::ifstream in(QP_SELECTION_GOLDEN);
  ASSERT_TRUE(in) << "cannot open " << QP_SELECTION_GOLDEN;
  std::map<std::string, std::pair<long long, std::string>> expected;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::string kind, hash;
    int n = 0, last = 0;
    long long items = 0;
    f >> kind >> n >> last >> items >> hash;
    expected[kind + " " + std::to_string(n) + " " + std::to_string(last)] = {items, hash};
  }
  const auto blocks = qp::testing::golden_blocks();
  ASSERT_EQ(blocks.size(), expected.size());
  long long items = 0;
  for (const auto& b : blocks) {
    const std::string key = b.kind + " " + std::to_string(b.n) + " " + std::to_string(b.last);
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(b.hash));
    auto it = expected.find(key);
    ASSERT_NE(it, expected.end()) << key;
    EXPECT_EQ(b.items, it->second.first) << key;
    EXPECT_EQ(hash, it->second.second)
        << key << ": answers differ; compare `qp_selection_golden --lines " << key
        << "` with the output of the commit that wrote the file";
    items += b.items;
  }
  EXPECT_GT(items, 100000);
}

}  // namespace
