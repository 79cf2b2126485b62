# Chapter 7: missile autopilot (LFT gain scheduling).  Rules are added with the
# LFT synthesis (design id missile_gs).
