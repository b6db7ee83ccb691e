// Placeholder translation unit until the physics issue lands the TOML loader.
#include "physics/airframe.h"
