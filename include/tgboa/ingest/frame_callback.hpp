#pragma once
// A non-owning reference to a callable taking `const DecodedFrame&` (a
// function_ref): two pointers, no allocation, so run() can take any lambda
// without std::function's heap storage. The callable must outlive the call it
// is passed to; run() never keeps it after returning.

#include <memory>
#include <type_traits>

#include "tgboa/ingest/decoded_frame.hpp"

namespace tgboa::ingest {

class FrameCallback {
 public:
  template <class F>
    requires(!std::is_same_v<std::remove_cvref_t<F>, FrameCallback> &&
             std::is_invocable_v<std::remove_reference_t<F>&, const DecodedFrame&>)
  FrameCallback(F&& f) noexcept  // NOLINT(google-explicit-constructor): used like a function parameter
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_([](void* object, const DecodedFrame& frame) {
          (*static_cast<std::remove_reference_t<F>*>(object))(frame);
        }) {}

  void operator()(const DecodedFrame& frame) const { call_(object_, frame); }

 private:
  void* object_;
  void (*call_)(void*, const DecodedFrame&);
};

}  // namespace tgboa::ingest
