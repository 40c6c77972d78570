// libFuzzer target: the input bytes are the request body of one endpoint, chosen at build
// time (QP_FUZZ_ENDPOINT names it). Any answer that fails check_response aborts, so libFuzzer
// keeps the input; ASan and UBSan catch the rest.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "endpoints.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const qp::api::ApiConfig config = qp::fuzz::fuzz_config();
  const std::string_view body(reinterpret_cast<const char*>(data), size);
  const qp::api::Response response = qp::fuzz::call_endpoint(QP_FUZZ_ENDPOINT, body, config);
  const std::string problem = qp::fuzz::check_response(QP_FUZZ_ENDPOINT, response);
  if (!problem.empty()) {
    std::fprintf(stderr, "bad answer from %s: %s\nstatus %d body %.500s\n", QP_FUZZ_ENDPOINT,
                 problem.c_str(), response.status, response.body.c_str());
    std::abort();
  }
  return 0;
}
