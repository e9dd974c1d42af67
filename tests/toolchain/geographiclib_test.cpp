// GeographicLib: local ENU <-> geodetic and UTM, as georeferencing uses them.
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <gtest/gtest.h>

TEST(Toolchain, GeographicLibEnuRoundTripAndUtmZone) {
  const double lat0 = 30.5285, lon0 = 114.3571, h0 = 25.0;  // Wuhan
  GeographicLib::LocalCartesian enu(lat0, lon0, h0);
  double lat, lon, h;
  enu.Reverse(1000.0, -500.0, 3.0, lat, lon, h);
  double x, y, z;
  enu.Forward(lat, lon, h, x, y, z);
  EXPECT_NEAR(x, 1000.0, 1e-6);
  EXPECT_NEAR(y, -500.0, 1e-6);
  EXPECT_NEAR(z, 3.0, 1e-6);
  // 1 km east is about 0.0104 degrees of longitude at 30.5 degrees north.
  EXPECT_NEAR(lon - lon0, 1000.0 / (6378137.0 * std::cos(lat0 * M_PI / 180.0)) * 180.0 / M_PI, 1e-5);

  int zone;
  bool north;
  double e, n;
  GeographicLib::UTMUPS::Forward(lat0, lon0, zone, north, e, n);
  EXPECT_EQ(zone, 50);
  EXPECT_TRUE(north);
}
