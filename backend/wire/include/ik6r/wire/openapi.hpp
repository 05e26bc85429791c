#pragma once
// The OpenAPI 3.0 document served at /api/v1/openapi.json. Kept next to the routes it
// describes; tests/backend walks every path in it against the running server.
#include "ik6r/wire/api.hpp"

namespace ik6r::server {

Json openApiDocument(const ArmDescription& arm, const std::string& version);

}  // namespace ik6r::server
