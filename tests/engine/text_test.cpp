#include "engine/text.h"

#include <catch2/catch.hpp>

using namespace swarmex;

TEST_CASE("quoted text is a TOML basic string and a JSON string", "[text]") {
  CHECK(quote_text("plain") == "\"plain\"");
  CHECK(quote_text("a \"b\" \\ c") == "\"a \\\"b\\\" \\\\ c\"");
  CHECK(quote_text(std::string("tab\there\n")) == "\"tab\\u0009here\\u000a\"");
}

TEST_CASE("a real-time factor keeps two decimals below 10x and none above", "[text]") {
  CHECK(real_time_text(0.312) == "0.31");  // a 10,000-robot range run, once printed "0"
  CHECK(real_time_text(0.004) == "0.00");
  CHECK(real_time_text(9.994) == "9.99");
  CHECK(real_time_text(10.0) == "10");
  CHECK(real_time_text(338.4) == "338");
}
