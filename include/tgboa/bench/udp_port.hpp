#pragma once
// A free UDP port on 127.0.0.1 for the bench's RTP loopback and the tests.
// Threading: any thread.

namespace tgboa::bench {

// Bound and released, so another process may take it before the caller
// binds it; drawn at random below the kernel's ephemeral range, so only
// another caller of this function can (rarely) race for the same port.
// Throws std::runtime_error when none is free.
[[nodiscard]] int free_udp_port();

}  // namespace tgboa::bench
