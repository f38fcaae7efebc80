// Choosing the epoch to ship (saga/train/selection.hpp): log.csv's validation rows, the kept epoch
// files, the rule, and Spearman's rank correlation against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <tuple>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/train/selection.hpp"
#include "support/error_message.hpp"

namespace {

using saga::train::EpochCandidate;
using saga::train::SelectBy;

std::string temp_dir(const std::string& name) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("saga_selection_" + name)).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

const char* kHeader = "epoch,step,split,samples,loss,collision_choice\n";

TEST(Selection, TheLastValidationRowOfEachEpochCounts) {
  const std::string dir = temp_dir("rows");
  const auto rows = saga::train::read_validation_rows(write(
      dir + "/log.csv", std::string(kHeader) + "0,6,train,10,9.0,\n0,6,val,10,2.5,0.3\r\n1,12,val,10,nan,oops\n"
                                                 "1,12,val,10,2.6,0.2\n2,18,val,10,2.3,0.1\n"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows.at(0).collision_choice, 0.3);  // a CRLF line reads as its value
  EXPECT_DOUBLE_EQ(rows.at(1).loss, 2.6);               // the repeated row replaces the bad one before it
  EXPECT_DOUBLE_EQ(rows.at(1).collision_choice, 0.2);
  EXPECT_DOUBLE_EQ(rows.at(2).loss, 2.3);
}

TEST(Selection, ARowStillBeingWrittenIsLeftOutAndBadLogsAreNamed) {
  const std::string dir = temp_dir("bad");
  bool partial = false;
  const auto rows = saga::train::read_validation_rows(
      write(dir + "/a.csv", std::string(kHeader) + "0,6,val,10,2.5,0.3\n1,12,val,10,2.4,0."), &partial);
  EXPECT_TRUE(partial);
  EXPECT_EQ(rows.size(), 1u);
  const auto message = [&](const std::string& text) {
    return saga::testing::error_message([&] { saga::train::read_validation_rows(write(dir + "/b.csv", text)); });
  };
  EXPECT_NE(message("").find("is empty"), std::string::npos);
  EXPECT_NE(message("epoch,split,loss\n").find("no column 'collision_choice'"), std::string::npos);
  EXPECT_NE(message(std::string(kHeader) + "0,6,val,10\n").find("line 2 has 4 fields, the header 6"), std::string::npos);
  EXPECT_NE(message(std::string(kHeader) + "0,6,val,10,2.5,oops\n").find("line 2's collision_choice is 'oops'"),
            std::string::npos);
  EXPECT_NE(message(std::string(kHeader) + "0,6,val,10,2.5,\n").find("has no collision choice"), std::string::npos);
  EXPECT_NE(message(std::string(kHeader) + "-1,6,val,10,2.5,0.1\n").find("not an epoch number"), std::string::npos);
}

TEST(Selection, OnlyRegularFilesNamedAsTheTrainerNamesThemAreKeptEpochs) {
  const std::string dir = temp_dir("files");
  for (const char* f : {"epoch-002.pt", "epoch-010.pt", "epoch-1000.pt", "epoch-41.ptx", "epoch-+01.pt", "epoch- 02.pt",
                        "epoch-41.pt", "epoch-0003.pt", "epoch-000.pt", "model.pt"})
    write(dir + "/" + f, "x");
  std::filesystem::create_directories(dir + "/epoch-004.pt");
  const auto kept = saga::train::kept_epochs(dir);
  std::vector<std::string> names;
  for (const auto& k : kept) names.push_back(k.name + "@" + std::to_string(k.epoch));
  EXPECT_EQ(names, (std::vector<std::string>{"epoch-002@2", "epoch-010@10", "epoch-1000@1000"}));
}

TEST(Selection, TheRuleAgreesWithBruteForceOverSeededCases) {
  saga::Rng rng(7);
  for (int round = 0; round < 500; ++round) {
    std::vector<EpochCandidate> c(1 + rng.below(6));
    for (size_t i = 0; i < c.size(); ++i) {
      c[i].epoch = static_cast<int>(i) + 1;
      c[i].val_collision = 0.1 * static_cast<double>(rng.below(3));  // ties are common
      c[i].val_loss = 2.0 + 0.1 * static_cast<double>(rng.below(2));
      c[i].successes = static_cast<int>(rng.below(3));
    }
    for (const SelectBy by : {SelectBy::kHeldOut, SelectBy::kFlights}) {
      // Brute force: the lexicographic best of (-successes if flights, collision, loss, -epoch).
      const auto key = [by](const EpochCandidate& k) {
        return std::make_tuple(by == SelectBy::kFlights ? -k.successes : 0, k.val_collision, k.val_loss, -k.epoch);
      };
      size_t want = 0;
      for (size_t i = 1; i < c.size(); ++i)
        if (key(c[i]) < key(c[want])) want = i;
      ASSERT_EQ(saga::train::choose_epoch(c, by), want) << "round " << round;
    }
  }
  // Successes decide over the held-out figure when flying, never when not.
  std::vector<EpochCandidate> two(2);
  two[0].epoch = 1, two[0].val_collision = 0.1, two[0].successes = 3;
  two[1].epoch = 2, two[1].val_collision = 0.2, two[1].successes = 5;
  EXPECT_EQ(saga::train::choose_epoch(two, SelectBy::kHeldOut), 0u);
  EXPECT_EQ(saga::train::choose_epoch(two, SelectBy::kFlights), 1u);
}

TEST(Selection, SpearmanIsPearsonOfMeanRanks) {
  // Without ties: 1 - 6 sum(d^2) / (n (n^2 - 1)), over seeded permutations.
  saga::Rng rng(11);
  for (int round = 0; round < 200; ++round) {
    const size_t n = 2 + rng.below(10);
    std::vector<double> a(n), b(n);
    std::iota(a.begin(), a.end(), 0.0);
    std::iota(b.begin(), b.end(), 0.0);
    for (size_t i = n - 1; i > 0; --i) std::swap(b[i], b[rng.below(i + 1)]);
    double d2 = 0;
    for (size_t i = 0; i < n; ++i) d2 += (a[i] - b[i]) * (a[i] - b[i]);
    const double nn = static_cast<double>(n);
    ASSERT_NEAR(saga::train::spearman(a, b), 1 - 6 * d2 / (nn * (nn * nn - 1)), 1e-12);
  }
  // With ties: ranks a = 1, 2.5, 2.5, 4 and b = 1, 3, 2, 4, Pearson's r of those.
  EXPECT_NEAR(saga::train::spearman({1, 2, 2, 3}, {1, 3, 2, 4}), 4.5 / std::sqrt(4.5 * 5.0), 1e-12);
  EXPECT_TRUE(std::isnan(saga::train::spearman({1, 1, 1}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(saga::train::spearman({1}, {2})));
  EXPECT_THROW(saga::train::spearman({1, 2}, {1}), saga::Error);
}

}  // namespace
