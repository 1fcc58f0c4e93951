#include "test_meshes.hpp"
