// The bench's process-level helpers: the allocation probe client (not built,
// failing, or printing JSON), the free UDP port, and the counting allocator
// itself (a deliberate allocation is counted).

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>

#include "support/run_process.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/bench/alloc_probe.hpp"
#include "tgboa/bench/udp_port.hpp"

namespace tgboa::bench {
namespace {

// Escapes the pointer, so the allocation cannot be elided.
void* volatile g_sink = nullptr;

std::string write_script(const std::string& dir, const std::string& body) {
  const std::string path = dir + "/probe.sh";
  std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
  std::filesystem::permissions(path, std::filesystem::perms::owner_all);
  return path;
}

TEST(AllocProbe, MissingProbeIsANoteNotAnError) {
  std::string note;
  EXPECT_TRUE(measure_allocations({"", "v.mkv", 10, ""}, note).is_null());
  EXPECT_NE(note.find("not built"), std::string::npos) << note;
  note.clear();
  EXPECT_TRUE(measure_allocations({"/nonexistent/tgboa_bench_allocs", "v.mkv", 10, ""}, note).is_null());
  EXPECT_NE(note.find("not built"), std::string::npos) << note;
}

TEST(AllocProbe, PassesItsArgumentsAndParsesTheJson) {
  const std::string dir = testing::make_temp_dir("allocprobe");
  // Echoes its arguments back as JSON: FILE --warmup N [--config F].
  const std::string exe =
      write_script(dir, R"(printf '{"args":["%s","%s","%s","%s","%s"],"pipeline":{"operator_new_per_frame":0}}' "$1" "$2" "$3" "$4" "$5")");
  std::string note;
  const nlohmann::json j = measure_allocations({exe, "my video.mkv", 25, "a b.yaml"}, note);
  ASSERT_FALSE(j.is_null()) << note;
  EXPECT_EQ(j["args"], nlohmann::json({"my video.mkv", "--warmup", "25", "--config", "a b.yaml"}));
  EXPECT_EQ(j["pipeline"]["operator_new_per_frame"], 0);
  std::filesystem::remove_all(dir);
}

TEST(AllocProbe, FailureOrNoJsonIsANote) {
  const std::string dir = testing::make_temp_dir("allocprobe");
  std::string note;
  EXPECT_TRUE(measure_allocations({write_script(dir, "echo '{}'; exit 3"), "v.mkv", 1, ""}, note).is_null());
  EXPECT_NE(note.find("failed"), std::string::npos) << note;
  note.clear();
  EXPECT_TRUE(measure_allocations({write_script(dir, "echo not json"), "v.mkv", 1, ""}, note).is_null());
  EXPECT_NE(note.find("failed"), std::string::npos) << note;
  std::filesystem::remove_all(dir);
}

TEST(UdpPort, IsFreeOnLoopback) {
  const int port = free_udp_port();
  ASSERT_GT(port, 0);
  ASSERT_LE(port, 65535);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ::close(fd);
}

TEST(AllocCounter, CountsADeliberateAllocation) {
  const AllocCounter counter;
  auto p = std::make_unique<std::uint64_t>(42);
  g_sink = p.get();
  EXPECT_EQ(counter.count(), 1u);
  EXPECT_EQ(counter.per_iteration(2), 0.5);
}

}  // namespace
}  // namespace tgboa::bench
