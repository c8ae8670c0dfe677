// tgboa keygen srtp|mavlink FILE [--cipher C] [--force]
// Writes a fresh random key, hex, mode 0600: the SRTP master key + salt of
// a cipher suite, or the 32-byte MAVLink 2 signing secret. The same file
// goes to both ends of the link (docs/security.md).
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/key_file.hpp"
#include "tgboa/core/params.hpp"
#include "tgboa/ingest/srtp_params.hpp"
#include "tgboa/mavlink/signing.hpp"

namespace tgboa::app {

void add_keygen_command(CLI::App& app, CommandRegistry& registry) {
  struct Options {
    std::string kind;
    std::string file;
    std::string cipher = "aes-128-icm";
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "keygen", "Write a random key file (mode 0600): srtp (video, --srtp-key) or mavlink (signing, --mavlink-key)");
  sub->add_option("kind", opt->kind, "srtp or mavlink")->required()->check(CLI::IsMember({"srtp", "mavlink"}));
  sub->add_option("file", opt->file, "Where to write the key (refuses to replace one without --force)")->required();
  sub->add_option("--cipher", opt->cipher,
                  "srtp: the suite the key is for (its length): aes-128-icm (default), aes-256-icm, aes-128-gcm, "
                  "aes-256-gcm")
      ->check(CLI::IsMember({"aes-128-icm", "aes-256-icm", "aes-128-gcm", "aes-256-gcm"}));
  sub->add_flag("--force", opt->force, "Replace an existing file");
  registry.add(sub, [opt] {
    std::size_t length = mavlink::kSecretKeyLength;
    if (opt->kind == "srtp") {
      ingest::SrtpCipher cipher = ingest::SrtpCipher::kAes128Icm;
      for (const auto& c : ingest::kSrtpCipherChoices) {
        if (c.name == opt->cipher) cipher = c.value;
      }
      length = ingest::srtp_master_length_bytes(cipher);
    }
    core::write_key_file(opt->file, length, opt->force, "keygen");
    std::fprintf(stderr, "tgboa keygen: wrote a %zu-byte %s key to %s (mode 0600)\n", length, opt->kind.c_str(),
                 opt->file.c_str());
    return kExitOk;
  });
}

}  // namespace tgboa::app
