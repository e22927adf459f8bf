# the project's generated dress (fitted bodice + flared knee-length skirt), on the female reference body
name: dress
template: dress
gender: female
