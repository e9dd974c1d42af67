// PCL: voxel grid and statistical outlier removal, as the map export uses them.
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

TEST(Toolchain, PclVoxelGridAndOutlierRemoval) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) cloud->push_back(pcl::PointXYZ(i * 0.01f, j * 0.01f, 0.0f));  // 1 m square
  cloud->push_back(pcl::PointXYZ(0.5f, 0.5f, 5.0f));                                         // an outlier
  pcl::PointCloud<pcl::PointXYZ> voxels;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(0.1f, 0.1f, 0.1f);
  grid.filter(voxels);
  EXPECT_GE(voxels.size(), 100u);
  EXPECT_LE(voxels.size(), 121u + 1u);

  pcl::PointCloud<pcl::PointXYZ> kept;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(8);
  sor.setStddevMulThresh(1.0);
  sor.filter(kept);
  for (const auto& p : kept) EXPECT_LT(p.z, 1.0f);
  EXPECT_LT(kept.size(), cloud->size());
}
