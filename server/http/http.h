// The one place that includes cpp-httplib. <resolv.h> (pulled in by httplib.h) defines a `_res` macro that breaks
// Eigen and other headers included after it, so it is undefined here. Include this instead of <httplib.h>.
#pragma once

#include <httplib.h>

#ifdef _res
#undef _res
#endif
