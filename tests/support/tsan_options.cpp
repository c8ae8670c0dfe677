// Sanitizer set-up of every test binary (tgboa_add_test links it): the LSan
// suppressions under ASan, the TSan suppressions and GLib set-up under TSan;
// in other builds this file is empty.
//
// 1. Loads tests/ingest/tsan.supp without any environment set-up (ctest runs
//    the binary directly): the TSan runtime reads __tsan_default_options().
// 2. GLib 2.74 (Debian 12) recycles GstBuffer/GstMiniObject memory through
//    GSlice magazines that TSan cannot see, so a fresh buffer appears to race
//    with the previous owner of its memory. G_SLICE=always-malloc routes it
//    through malloc/free, which TSan tracks. GLib reads the variable in its
//    own constructor, before ours, so the binary re-executes itself once with
//    the variable set.

#if defined(__SANITIZE_THREAD__)
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" const char* __tsan_default_options() {
  // ignore_noninstrumented_modules: see tests/support/tsan.supp.
  return "suppressions=" TGBOA_SOURCE_DIR "/tests/support/tsan.supp ignore_noninstrumented_modules=1";
}

namespace {

[[gnu::constructor]] void reexec_with_malloc_gslice() {
  const char* current = std::getenv("G_SLICE");
  if (current != nullptr && std::string(current) == "always-malloc") return;
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::string arg;
  for (const char c : cmdline) {
    if (c == '\0') {
      args.push_back(arg);
      arg.clear();
    } else {
      arg += c;
    }
  }
  if (args.empty()) return;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  setenv("G_SLICE", "always-malloc", 1);
  execv("/proc/self/exe", argv.data());  // returns only on failure: then run as is
}

}  // namespace
#endif

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer reads this at exit; the list itself is tests/support/lsan.supp.
#include <fstream>
#include <iterator>
#include <string>

extern "C" const char* __lsan_default_suppressions() {
  static const std::string text = [] {
    std::ifstream in(TGBOA_SOURCE_DIR "/tests/support/lsan.supp");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }();
  return text.c_str();
}
#endif
