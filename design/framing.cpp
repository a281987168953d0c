// Step 5: framing. The first and last bits are '1': the slant-range decoder finds the tag's two
// outermost reflectors and divides the span between them by the bit count to get the bit spacing
// (MilliSign Sec. 7.2.1, "equally divided by the bit length between the first and last range
// values"). The payload is the bits between them: capacity = bits - 2.
//
// | input       | unit | valid range                       |
// |-------------|------|-----------------------------------|
// | payload     | -    | 0 .. 1022 characters of '0'/'1'   |
// | d_x         | m    | > 0                               |
// | cr_length_x | m    | >= 0 (CR footprint along x)       |
// | max_x       | m    | > 0 (footprint limit along x)     |
// | margin      | m    | >= 0 (base plate beyond the CRs)  |
#include <cmath>
#include <stdexcept>

#include "design/steps.h"

namespace tagforge::design {

void validatePayload(const std::string& payload) {
  if (payload.size() > 1022)
    throw std::invalid_argument("payload has " + std::to_string(payload.size()) +
                                " bits; at most 1022 (1024 with the two framing bits)");
  for (size_t i = 0; i < payload.size(); ++i)
    if (payload[i] != '0' && payload[i] != '1')
      throw std::invalid_argument("payload bit " + std::to_string(i) + " is '" + std::string(1, payload[i]) +
                                  "'; bits must be '0' or '1'");
}

std::string frameBits(const std::string& payload) {
  validatePayload(payload);
  return "1" + payload + "1";
}

int payloadCapacity(int total_bits) { return std::max(0, total_bits - 2); }

int maxBitsInLength(double max_x, double d_x, double cr_length_x, double margin) {
  TF_CHECK_GT(d_x, 0.0);
  const double free = max_x - cr_length_x - 2 * margin;
  if (free < -1e-12) return 0;
  return static_cast<int>(std::floor(free / d_x + 1e-9)) + 1;
}

FramingResult chooseFraming(const std::string& payload, double d_x, double cr_length_x, double max_x, double margin) {
  FramingResult r;
  r.bits = frameBits(payload);
  r.payload_bits = static_cast<int>(payload.size());
  r.payload_capacity = payloadCapacity(static_cast<int>(r.bits.size()));
  r.max_bits_footprint = maxBitsInLength(max_x, d_x, cr_length_x, margin);
  r.max_payload_footprint = payloadCapacity(r.max_bits_footprint);
  r.reason = "first and last bits '1' frame the payload (the decoder takes the bit spacing from them): " +
             std::to_string(r.bits.size()) + " bits carry " + std::to_string(r.payload_capacity) +
             " payload bits; the footprint limit along x allows " + std::to_string(r.max_bits_footprint) +
             " bits (" + std::to_string(r.max_payload_footprint) + " payload bits) at this pitch";
  if (r.max_bits_footprint < static_cast<int>(r.bits.size())) r.reason += " -- EXCEEDS the footprint limit";
  return r;
}

}  // namespace tagforge::design
