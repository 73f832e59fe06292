#include <IpStdCInterface.h>
#include <HSLLoader.h>
