/* hemi.c — hemisphere disks (stub). */
#include "internal.h"
