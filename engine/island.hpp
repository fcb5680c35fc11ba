#pragma once
// The simulation island of a multibody link, for the constraints of the project's own on
// Bullet's btMultiBodyConstraint (getIslandIdA / getIslandIdB): the island tag of the
// link's collider (the base's for link -1), or -1 when the link has none.

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

namespace fbsim::engine {

inline int islandOf(const btMultiBody* body, int link) {
  if (!body) return -1;
  const btMultiBodyLinkCollider* col = link < 0 ? body->getBaseCollider() : body->getLink(link).m_collider;
  return col ? col->getIslandTag() : -1;
}

}  // namespace fbsim::engine
