#include "check.h"
int main(void){CHECK(0);return check_done("x");}
