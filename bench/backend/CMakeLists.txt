# Load benchmark tools for the server (not registered as tests: speed is measured, not asserted).
# Run bench/backend/run_load.sh BUILD_DIR.
find_package(Boost 1.81 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
add_executable(ik6r-bench-ws-roundtrip ws_roundtrip.cpp)
target_link_libraries(ik6r-bench-ws-roundtrip PRIVATE Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
ik6r_strict_warnings(ik6r-bench-ws-roundtrip)
