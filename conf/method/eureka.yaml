# Eureka: N rounds of K rewards, every candidate trained from scratch for scale.epochs_eureka
name: eureka
