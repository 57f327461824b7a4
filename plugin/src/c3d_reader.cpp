#include "jointkin/c3d_reader.h"
