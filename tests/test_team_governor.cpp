// The team of each iteration (util/team_governor.h): all cores while the process is not
// preempted, one thread while one measured faster beside other work, an explicit count kept.
#include <gtest/gtest.h>

#include <vector>

#include "util/team_governor.h"

namespace md {
namespace {

constexpr long kPreempted = 20;  // involuntary switches in a contended iteration of 0.1 s

// Feeds `governor` iterations whose time depends on the team it chose, and returns the teams.
template <typename SecondsOfTeam>
std::vector<int> run(TeamGovernor& governor, int iterations, SecondsOfTeam seconds_of, long preemptions) {
  std::vector<int> teams;
  for (int i = 0; i < iterations; ++i) {
    teams.push_back(governor.team());
    governor.iteration_done(seconds_of(governor.team()), preemptions);
  }
  return teams;
}

TEST(TeamGovernor, AQuietRunKeepsEveryCore) {
  TeamGovernor governor(0, 2);
  const auto teams = run(
      governor, 100, [](int team) { return team == 2 ? 0.05 : 0.1; }, 0);
  EXPECT_EQ(teams, std::vector<int>(100, 2));
}

TEST(TeamGovernor, AFewPreemptionsAreNotContention) {
  TeamGovernor short_iterations(0, 2);  // 3 switches in 17 ms: a daemon woke
  EXPECT_EQ(run(
                short_iterations, 50, [](int) { return 0.017; }, 3),
            std::vector<int>(50, 2));
  TeamGovernor long_iterations(0, 2);  // 20 in 0.25 s: 80 a second, below a busy process's
  EXPECT_EQ(run(
                long_iterations, 50, [](int) { return 0.25; }, 20),
            std::vector<int>(50, 2));
}

TEST(TeamGovernor, AnExplicitThreadCountIsKeptWhateverHappens) {
  for (int requested : {1, 2, 4}) {
    TeamGovernor governor(requested, 2);
    const auto teams = run(
        governor, 30, [](int team) { return team == 1 ? 0.05 : 0.2; }, kPreempted);
    EXPECT_EQ(teams, std::vector<int>(30, requested));
  }
}

TEST(TeamGovernor, BesideABusyProcessOneThreadIsKeptWhileItIsFaster) {
  TeamGovernor governor(0, 2);
  const auto teams = run(
      governor, 20, [](int team) { return team == 1 ? 0.10 : 0.12; }, kPreempted);
  // A contended iteration on 2, one timed on 1, held 8, 2 timed again (slower), held 8 on 1, ...
  std::vector<int> expected = {2, 1};
  expected.insert(expected.end(), TeamGovernor::kHoldIterations, 1);
  expected.push_back(2);
  expected.insert(expected.end(), TeamGovernor::kHoldIterations, 1);
  expected.push_back(2);
  EXPECT_EQ(teams, expected);
}

TEST(TeamGovernor, AllCoresStayWhenTheyAreFasterEvenContended) {
  TeamGovernor governor(0, 2);  // a large mesh: two threads gain even with one core shared
  const auto teams = run(
      governor, 20, [](int team) { return team == 1 ? 0.10 : 0.085; }, kPreempted);
  // Each contended watch tries one thread once, and all cores win and are held.
  std::vector<int> expected = {2, 1};
  expected.insert(expected.end(), TeamGovernor::kHoldIterations, 2);
  expected.insert(expected.end(), {2, 1});
  expected.insert(expected.end(), TeamGovernor::kHoldIterations, 2);
  EXPECT_EQ(teams, expected);
}

TEST(TeamGovernor, OneThreadMustBeClearlyFasterToBeKept) {
  TeamGovernor governor(0, 2);  // one thread 2 % faster: within a timing's noise
  const auto teams = run(
      governor, 11, [](int team) { return team == 1 ? 0.100 : 0.102; }, kPreempted);
  std::vector<int> expected = {2, 1};
  expected.insert(expected.end(), TeamGovernor::kHoldIterations, 2);
  expected.push_back(2);
  EXPECT_EQ(teams, expected);
}

TEST(TeamGovernor, AllCoresComeBackWhenTheBusyProcessEnds) {
  TeamGovernor governor(0, 2);
  run(
      governor, 2, [](int team) { return team == 1 ? 0.10 : 0.12; }, kPreempted);
  ASSERT_EQ(governor.team(), 1);
  // Quiet from here: two threads take half the time once tried, and stay.
  const auto teams = run(
      governor, 30, [](int team) { return team == 1 ? 0.10 : 0.05; }, 0);
  std::vector<int> expected(TeamGovernor::kHoldIterations, 1);
  expected.insert(expected.end(), 30 - TeamGovernor::kHoldIterations, 2);
  EXPECT_EQ(teams, expected);
}

TEST(TeamGovernor, OneCoreIsNeverGoverned) {
  TeamGovernor governor(0, 1);
  const auto teams = run(
      governor, 10, [](int) { return 0.1; }, kPreempted);
  EXPECT_EQ(teams, std::vector<int>(10, 1));
}

}  // namespace
}  // namespace md
