#include <iostream>

#include "saga/core/quintic.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

int main() {
  const saga::world::GeometricWorld world(saga::world::generate_pillars({}, 7));
  saga::State a, b;
  b.position = saga::Vec3(5, 0, 0);
  const saga::Quintic q(a, b, 2.0);
  const double d = world.distance(world.spec().start);
  std::cout << "consumer: saga " << saga::version() << ", " << world.spec().obstacles.size()
            << " pillars, clearance " << d << " m, quintic end " << q.position(2.0).x() << "\n";
  return (world.spec().obstacles.size() == 200 + 175 &&  // the region, then the band around it
           d > 0 && q.position(2.0).x() == 5.0) ? 0 : 1;
}
