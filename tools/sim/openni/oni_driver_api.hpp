#pragma once
// Debian's Driver/OniDriverAPI.h without XnLib: ONI_EXPORT_DRIVER allocates the driver with
// XnLib's XN_NEW/XN_DELETE, which libopenni2-dev does not ship, so they are plain new/delete here.
// Every plugin source includes OpenNI's driver API through this header.

#ifndef XN_NEW
#define XN_NEW(type, ...) new type(__VA_ARGS__)
#endif
#ifndef XN_DELETE
#define XN_DELETE(p) delete (p)
#endif

#include <Driver/OniDriverAPI.h>
