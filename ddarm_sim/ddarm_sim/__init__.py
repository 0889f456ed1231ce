"""PyBullet simulator node of the MIT direct-drive arm: closed-chain linkage, drives, sensors, clock."""
