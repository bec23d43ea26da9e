# Eureka's ShadowHandUpsideDownGPTPPO.yaml has ShadowHandPPO.yaml's settings.
defaults:
  - shadow_hand
  - _self_
