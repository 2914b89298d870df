scene: ../scenes/liver.yaml
