# fit/ — post stages. C11 for the stages; C++17 is enabled here and only here, for the
# Ceres bridge (extern "C" API) that the Walter fit issue adds.
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
