// libFuzzer target for the request layer: the input is read as a request for the API router
// (decode_request: method, path and query, Content-Type, body) and dispatched. Any answer
// that fails check_dispatch aborts, so libFuzzer keeps the input.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "endpoints.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const qp::api::HttpRequest request =
      qp::fuzz::decode_request(std::string_view(reinterpret_cast<const char*>(data), size));
  const qp::api::Response response = qp::fuzz::fuzz_router().dispatch(request);
  const std::string problem = qp::fuzz::check_dispatch(request, response);
  if (!problem.empty()) {
    std::fprintf(stderr, "bad answer to %s %s: %s\nstatus %d type %s body %.500s\n",
                 request.method.c_str(), request.path.c_str(), problem.c_str(), response.status,
                 response.content_type.c_str(), response.body.c_str());
    std::abort();
  }
  return 0;
}
