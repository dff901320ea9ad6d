// libFuzzer harness for the polygon-mesh readers: every input goes through both
// bezcore::parse_obj and bezcore::parse_off (the OFF reader refuses anything without its header
// at once, so the cost is small and both get every mutation).
//
// The contract, the limits and the invariant checker are those of fuzz_bv_parser.cpp, included
// here without its entry point. Run through tools/fuzz.sh; see docs/FUZZING.md.
#define BEZCORE_FUZZ_NO_BV_ENTRY 1
#include "fuzz_bv_parser.cpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    bezfuzz::fuzz_one(&bezcore::parse_obj, "parse_obj", data, size);
    bezfuzz::fuzz_one(&bezcore::parse_off, "parse_off", data, size);
    return 0;
}
