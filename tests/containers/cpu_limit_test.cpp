// cgroup_cpu_limit() against fake cgroup trees written in a temporary directory: v1, v2, hybrid,
// "max", a parent's quota, cgroup namespaces, missing and malformed files.
#include "server/cpu_limit.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace lightcast::server {
namespace {

namespace fs = std::filesystem;

class FakeCgroupTree : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("lightcast-cgroup-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // Writes `text` to root_/relative, creating its directories.
  void write(const std::string& relative, const std::string& text) {
    const fs::path file = root_ / relative;
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
  }

  // A cgroup v2-only host (Debian 12, Kubernetes on a current node).
  void v2_host(const std::string& group) {
    write("proc/self/cgroup", "0::" + group + "\n");
    write("proc/self/mountinfo",
          "22 27 0:21 / /proc rw,nosuid,nodev,noexec,relatime shared:12 - proc proc rw\n"
          "26 23 0:23 / /sys/fs/cgroup rw,nosuid,nodev,noexec,relatime shared:4 - cgroup2 "
          "cgroup2 rw,nsdelegate,memory_recursiveprot\n");
  }

  // A cgroup v1 host with cpu and cpuacct co-mounted (docker on an older node).
  void v1_host(const std::string& group, const std::string& mount_root = "/") {
    write("proc/self/cgroup",
          "12:memory:" + group + "\n4:cpu,cpuacct:" + group + "\n1:name=systemd:" + group + "\n");
    write("proc/self/mountinfo",
          "33 25 0:29 " + mount_root +
              " /sys/fs/cgroup/cpu,cpuacct rw,nosuid,nodev,noexec,relatime shared:15 - cgroup "
              "cgroup rw,cpu,cpuacct\n"
              "34 25 0:30 " +
              mount_root +
              " /sys/fs/cgroup/memory rw,nosuid,nodev,noexec,relatime shared:16 - cgroup cgroup "
              "rw,memory\n");
  }

  fs::path root_;
};

TEST_F(FakeCgroupTree, V2QuotaOverPeriod) {
  v2_host("/kubepods/pod1/ctr");
  write("sys/fs/cgroup/kubepods/pod1/ctr/cpu.max", "150000 100000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 1.5);
}

TEST_F(FakeCgroupTree, V2MaxIsNoLimit) {
  v2_host("/user.slice");
  write("sys/fs/cgroup/user.slice/cpu.max", "max 100000\n");
  EXPECT_FALSE(cgroup_cpu_limit(root_).has_value());
}

TEST_F(FakeCgroupTree, V2ParentQuotaCapsTheChild) {
  // The pod's group limits to 2 CPUs; the container's own group says max.
  v2_host("/kubepods/pod1/ctr");
  write("sys/fs/cgroup/kubepods/pod1/cpu.max", "200000 100000\n");
  write("sys/fs/cgroup/kubepods/pod1/ctr/cpu.max", "max 100000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 2.0);
}

TEST_F(FakeCgroupTree, V2SmallestOfChildAndParent) {
  v2_host("/a/b");
  write("sys/fs/cgroup/a/cpu.max", "400000 100000\n");
  write("sys/fs/cgroup/a/b/cpu.max", "50000 100000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 0.5);
}

TEST_F(FakeCgroupTree, V2NamespacedContainerSeesItsGroupAsRoot) {
  // In a private cgroup namespace /proc/self/cgroup says "0::/" and the group is the mount root.
  v2_host("/");
  write("sys/fs/cgroup/cpu.max", "300000 100000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 3.0);
}

TEST_F(FakeCgroupTree, V2GroupMissingUnderMountFallsBackToMountPoint) {
  // A host path that this mount does not show: the mount point is the container's own group.
  v2_host("/system.slice/docker-abc.scope");
  write("sys/fs/cgroup/cpu.max", "100000 100000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 1.0);
}

TEST_F(FakeCgroupTree, V1QuotaOverPeriod) {
  v1_host("/docker/abc");
  write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_quota_us", "250000\n");
  write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_period_us", "100000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 2.5);
}

TEST_F(FakeCgroupTree, V1MinusOneIsNoLimit) {
  v1_host("/docker/abc");
  write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_quota_us", "-1\n");
  write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_period_us", "100000\n");
  EXPECT_FALSE(cgroup_cpu_limit(root_).has_value());
}

TEST_F(FakeCgroupTree, V1MountRootIsStrippedFromTheGroupPath) {
  // docker on v1 without a cgroup namespace: /proc/self/cgroup shows the host path
  // /docker/abc, and the mount inside the container shows that very group at its mount point.
  v1_host("/docker/abc", "/docker/abc");
  write("sys/fs/cgroup/cpu,cpuacct/cpu.cfs_quota_us", "50000\n");
  write("sys/fs/cgroup/cpu,cpuacct/cpu.cfs_period_us", "100000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 0.5);
}

TEST_F(FakeCgroupTree, V1QuotaWithoutPeriodIsUnknown) {
  v1_host("/docker/abc");
  write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_quota_us", "50000\n");
  EXPECT_FALSE(cgroup_cpu_limit(root_).has_value());
}

TEST_F(FakeCgroupTree, HybridTakesTheV1CpuController) {
  // This machine's layout: v1 controllers plus an empty unified hierarchy without cpu.max.
  write("proc/self/cgroup", "1:cpu:/\n0::/\n");
  write("proc/self/mountinfo",
        "30 25 0:26 / /sys/fs/cgroup/unified rw - cgroup2 cgroup2 rw\n"
        "31 25 0:27 / /sys/fs/cgroup/cpu rw - cgroup cgroup rw,cpu\n");
  fs::create_directories(root_ / "sys/fs/cgroup/unified");
  write("sys/fs/cgroup/cpu/cpu.cfs_quota_us", "300000\n");
  write("sys/fs/cgroup/cpu/cpu.cfs_period_us", "200000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 1.5);
}

TEST_F(FakeCgroupTree, MissingFilesMeanNoLimit) {
  EXPECT_FALSE(cgroup_cpu_limit(root_).has_value());  // no /proc/self/cgroup at all
  v2_host("/a");
  fs::create_directories(root_ / "sys/fs/cgroup/a");
  EXPECT_FALSE(cgroup_cpu_limit(root_).has_value());  // no cpu.max (controller not enabled)
}

TEST_F(FakeCgroupTree, MalformedValuesAreIgnored) {
  v2_host("/a");
  for (const char* text : {"", "abc 100000", "100000 0", "-5 100000", "100000 x", "12x 100000"}) {
    write("sys/fs/cgroup/a/cpu.max", std::string(text) + "\n");
    EXPECT_FALSE(cgroup_cpu_limit(root_).has_value()) << "cpu.max: '" << text << "'";
  }
}

TEST_F(FakeCgroupTree, WithoutMountinfoTheUsualMountPointIsAssumed) {
  write("proc/self/cgroup", "0::/a\n");
  write("sys/fs/cgroup/a/cpu.max", "100000 50000\n");
  const std::optional<double> limit = cgroup_cpu_limit(root_);
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 2.0);
}

TEST_F(FakeCgroupTree, NeverReadsAboveTheMountPoint) {
  // A cpu.max planted above the mount point (outside the cgroup fs) must not count.
  v2_host("/a");
  write("sys/fs/cpu.max", "10000 100000\n");
  write("sys/fs/cgroup/a/cpu.max", "max 100000\n");
  EXPECT_FALSE(cgroup_cpu_limit(root_).has_value());
}

TEST(ThreadCountFor, RoundsUpAndClamps) {
  EXPECT_EQ(thread_count_for(std::nullopt, 8), 8u);
  EXPECT_EQ(thread_count_for(1.5, 8), 2u);
  EXPECT_EQ(thread_count_for(2.0, 8), 2u);
  EXPECT_EQ(thread_count_for(0.1, 8), 1u);   // at least one thread
  EXPECT_EQ(thread_count_for(64.0, 8), 8u);  // never more than the CPUs there are
  EXPECT_EQ(thread_count_for(3.0, 0), 1u);   // hardware_concurrency() may say 0
  EXPECT_EQ(thread_count_for(0.0, 4), 4u);   // not a limit
}

TEST(DefaultThreadCount, WithinOneAndTheCpusOfThisMachine) {
  const unsigned n = default_thread_count();
  EXPECT_GE(n, 1u);
  EXPECT_LE(n, std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace
}  // namespace lightcast::server
